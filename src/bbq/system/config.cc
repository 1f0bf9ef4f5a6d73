#include "bbq/system/config.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <sstream>
#include <tuple>
#include <type_traits>
#include <vector>

#include "bbq/io/text_file.h"

namespace bbq {
namespace {

// "file:line: " for a node's position (yaml-cpp counts lines from 0), "file: " without one.
std::string At(const std::string& file, const YAML::Mark& mark) {
  return mark.line >= 0 ? file + ":" + std::to_string(mark.line + 1) + ": " : file + ": ";
}

// A first pass over the parse events, for what the node tree cannot show: yaml-cpp keeps one of
// two equal keys, so a key (or a top-level section) given twice is refused here with the line
// of the second; so is a second document, and a key that is not a plain scalar.
class StructureCheck : public YAML::EventHandler {
 public:
  explicit StructureCheck(std::string file) : file_(std::move(file)) {}

  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents_ > 1)
      throw ConfigError(At(file_, mark) +
                        "a second YAML document ('---'); a config file holds one");
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { Scalar(mark, nullptr); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { Scalar(mark, nullptr); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string& value) override {
    Scalar(mark, &value);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    Open(mark, false);
  }
  void OnSequenceEnd() override { Close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    Open(mark, true);
  }
  void OnMapEnd() override { Close(); }

 private:
  struct Frame {
    bool map = false;
    bool want_key = true;              // a mapping's next event is a key
    std::string key;                   // its current key
    std::string path;                  // dotted path of this node's keys, "" or "planner."
    std::map<std::string, int> lines;  // key -> 1-based line
  };

  bool AtKey() const { return !frames_.empty() && frames_.back().map && frames_.back().want_key; }
  void Scalar(const YAML::Mark& mark, const std::string* value) {
    if (!AtKey()) return ValueDone();
    Frame& f = frames_.back();
    if (!value) throw ConfigError(At(file_, mark) + "a key must be a plain name");
    const auto [it, fresh] = f.lines.emplace(*value, mark.line + 1);
    if (!fresh)
      throw ConfigError(At(file_, mark) +
                        (frames_.size() == 1 ? "repeated section '" : "duplicate key '") + f.path +
                        *value + "' (first at line " + std::to_string(it->second) + ")");
    f.key = *value;
    f.want_key = false;
  }
  void Open(const YAML::Mark& mark, bool map) {
    if (AtKey()) throw ConfigError(At(file_, mark) + "a key must be a plain name");
    Frame f;
    f.map = map;
    if (!frames_.empty()) {
      const Frame& parent = frames_.back();
      f.path = parent.map ? parent.path + parent.key + "." : parent.path;
    }
    frames_.push_back(std::move(f));
  }
  void Close() {
    frames_.pop_back();
    ValueDone();
  }
  void ValueDone() {
    if (!frames_.empty() && frames_.back().map) frames_.back().want_key = true;
  }

  std::string file_;
  int documents_ = 0;
  std::vector<Frame> frames_;
};

// Parses YAML text after the structure check; `name` is the file in messages.
YAML::Node ParseText(const std::string& text, const std::string& name) {
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    StructureCheck check(name);
    while (parser.HandleNextDocument(check)) {
    }
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name + ": YAML syntax error: " + e.what());
  }
}

// Reads values from a YAML mapping into a struct through its visit() member. Every number is
// parsed from the scalar's text by io/validate.h.
class YamlReader {
 public:
  YamlReader(const YAML::Node& node, std::string file, std::string prefix)
      : node_(node), file_(std::move(file)), prefix_(std::move(prefix)) {}

  template <class T>
  void operator()(const char* name, T& field, double lo, double hi, const char* unit) {
    YAML::Mark mark;
    const YAML::Node n = Take(name, &mark);
    if (!n) return;
    constexpr bool kInt = std::is_same_v<T, int>;
    const NumberRange range{lo, hi, unit, kInt};
    if constexpr (std::is_same_v<T, double> || kInt) {
      field = static_cast<T>(
          ParseNumber(ScalarText(n, name, mark, range.Describe()), Source(name, mark), range));
    } else {  // std::array<double, N>
      if (!n.IsSequence() || n.size() != field.size())
        Fail(name, mark, Dump(n),
             "a list of " + std::to_string(field.size()) + " numbers, each " + range.Describe());
      for (size_t i = 0; i < field.size(); ++i) {
        const std::string element = std::string(name) + "[" + std::to_string(i) + "]";
        field[i] = ParseNumber(ScalarText(n[i], element.c_str(), mark, range.Describe()),
                               Source(element.c_str(), mark), range);
      }
    }
  }
  void operator()(const char* name, bool& field) {
    YAML::Mark mark;
    const YAML::Node n = Take(name, &mark);
    if (!n) return;
    try {
      field = n.as<bool>();
    } catch (const YAML::Exception&) {
      Fail(name, mark, Dump(n), "true or false");
    }
  }
  void operator()(const char* name, std::string& field) {
    YAML::Mark mark;
    const YAML::Node n = Take(name, &mark);
    if (!n) return;
    field = ScalarText(n, name, mark, "a string");
  }
  void operator()(const char* name, std::string& field, std::initializer_list<const char*> words) {
    YAML::Mark mark;
    const YAML::Node n = Take(name, &mark);
    if (!n) return;
    field =
        CheckChoice(ScalarText(n, name, mark, DescribeChoices(words)), Source(name, mark), words);
  }
  template <class S>
  void section(const char* name, S& sub) {
    YAML::Mark mark;
    const YAML::Node n = Take(name, &mark);
    if (!n) return;
    if (!n.IsMap()) Fail(name, mark, Dump(n), "a mapping of keys");
    YamlReader reader(n, file_, prefix_ + name + ".");
    sub.visit(reader);
    reader.RejectUnknown();
  }

  void RejectUnknown() const {
    if (!node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (!seen_.count(key))
        throw ConfigError(At(file_, kv.first.Mark()) + "unknown key '" + prefix_ + key + "'");
    }
  }

 private:
  // The value of key `name` (undefined if absent) and the key's position. A key with no value
  // (`name:` or `name: ~`) is refused: it would otherwise mean "keep the default" silently.
  YAML::Node Take(const char* name, YAML::Mark* mark) {
    seen_.insert(name);
    if (!node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar() || kv.first.Scalar() != name) continue;
      *mark = kv.first.Mark();
      if (kv.second.IsNull())
        throw ConfigError(At(file_, *mark) + prefix_ + name +
                          " has no value; give one or delete the line");
      return kv.second;
    }
    return YAML::Node(YAML::NodeType::Undefined);
  }
  std::string ScalarText(const YAML::Node& n, const char* name, const YAML::Mark& mark,
                         const std::string& allowed) const {
    if (!n.IsScalar()) Fail(name, mark, Dump(n), allowed);
    return n.Scalar();
  }
  // "file:line: planner.knots =" (the form io/validate.h quotes the value after).
  std::string Source(const char* name, const YAML::Mark& mark) const {
    return At(file_, mark) + prefix_ + name + " =";
  }
  [[noreturn]] void Fail(const char* name, const YAML::Mark& mark, const std::string& value,
                         const std::string& allowed) const {
    RefuseValue(Source(name, mark), value, allowed);
  }
  static std::string Dump(const YAML::Node& n) {
    YAML::Emitter e;
    e << YAML::Flow << n;
    return e.c_str();
  }

  YAML::Node node_;
  std::string file_, prefix_;
  std::set<std::string> seen_;
};

// Writes a struct as commented YAML through its visit() member.
class YamlWriter {
 public:
  explicit YamlWriter(int indent = 0) : indent_(indent) {}
  // A number nobody gave (NaN: a robot figure before the robot is loaded, RobotParams::kUnset)
  // is left out, so that the dump loads back to the same configuration.
  template <class T>
  void operator()(const char* name, T& field, double lo, double hi, const char* unit) {
    std::string value;
    if constexpr (std::is_same_v<T, double> || std::is_same_v<T, int>) {
      if (std::isnan(double(field))) return;
      value = FormatNumber(field);
    } else {
      for (double x : field)
        if (std::isnan(x)) return;
      value = "[";
      for (size_t i = 0; i < field.size(); ++i) value += (i ? ", " : "") + FormatNumber(field[i]);
      value += "]";
    }
    Line(name, value,
         std::string("# ") + unit + ", [" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]");
  }
  void operator()(const char* name, bool& field) { Line(name, field ? "true" : "false", ""); }
  void operator()(const char* name, std::string& field) { Line(name, Quoted(field), ""); }
  void operator()(const char* name, std::string& field, std::initializer_list<const char*> words) {
    Line(name, Quoted(field), "# " + DescribeChoices(words));
  }
  // A section with nothing to write (every number NaN: a robot not loaded) is left out too.
  template <class S>
  void section(const char* name, S& sub) {
    YamlWriter w(indent_ + 2);
    sub.visit(w);
    if (w.str().empty()) return;
    out_ << std::string(indent_, ' ') << name << ":\n";
    out_ << w.str();
  }
  std::string str() const { return out_.str(); }

 private:
  void Line(const char* name, const std::string& value, const std::string& comment) {
    std::string s = std::string(indent_, ' ') + name + ": " + value;
    if (!comment.empty()) s += std::string(std::max<int>(1, 44 - int(s.size())), ' ') + comment;
    out_ << s << "\n";
  }
  // A YAML double-quoted scalar.
  static std::string Quoted(const std::string& text) {
    std::string q = "\"";
    for (char c : text) q += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
    return q + "\"";
  }
  int indent_;
  std::ostringstream out_;
};

// Visits the struct tree with dotted names and hands the one field called `key` to `on_field`
// (a callable taking the field's declaration: name, field, then what the visit() gives).
template <class F>
class KeyFinder {
 public:
  KeyFinder(const std::string& key, F& on_field, std::string prefix = "")
      : key_(key), on_field_(on_field), prefix_(std::move(prefix)) {}
  template <class T, class... Rest>
  void operator()(const char* name, T& field, const Rest&... rest) {
    if (prefix_ + name != key_) return;
    on_field_(field, rest...);
    found_ = true;
  }
  void operator()(const char* name, std::string& field, std::initializer_list<const char*> words) {
    if (prefix_ + name != key_) return;
    on_field_(field, words);
    found_ = true;
  }
  template <class S>
  void section(const char* name, S& sub) {
    const std::string path = prefix_ + name + ".";
    if (key_.compare(0, path.size(), path) != 0) return;
    KeyFinder inner(key_, on_field_, path);
    sub.visit(inner);
    found_ = found_ || inner.found_;
  }
  bool found() const { return found_; }

 private:
  const std::string& key_;
  F& on_field_;
  std::string prefix_;
  bool found_ = false;
};

template <class F>
void VisitKey(Config& config, const std::string& key, F on_field) {
  KeyFinder<F> finder(key, on_field);
  config.visit(finder);
  if (!finder.found()) throw std::logic_error("config: no key '" + key + "'");
}

// Every [lo, hi] range of the randomize section has lo <= hi (after this file is applied);
// a refusal names the key's line in this file if the file gives it.
void CheckRandomizeRanges(const RandomizeParams& p, const YAML::Node& root,
                          const std::string& name) {
  for (const auto& [key, range] : p.Ranges()) {
    if (range[0] <= range[1]) continue;
    YAML::Mark mark = YAML::Mark::null_mark();
    if (const YAML::Node section = root["randomize"]; section && section.IsMap())
      for (const auto& kv : section)
        if (kv.first.IsScalar() && kv.first.Scalar() == key) mark = kv.first.Mark();
    RefuseValue(At(name, mark) + "randomize." + key + " =",
                "[" + FormatNumber(range[0]) + ", " + FormatNumber(range[1]) + "]",
                "a range [lo, hi] with lo <= hi");
  }
}

void LoadInto(Config& config, const std::string& text, const std::string& name) {
  const YAML::Node root = ParseText(text, name);
  if (!root.IsDefined() || root.IsNull()) return;  // an empty file (or comments only)
  if (!root.IsMap()) throw ConfigError(name + ": the top level must be a mapping of sections");
  try {
    YamlReader reader(root, name, "");
    config.visit(reader);
    reader.RejectUnknown();
    CheckRandomizeRanges(config.randomize, root, name);
  } catch (const ConfigError&) {
    throw;
  } catch (const UsageError& e) {  // a refusal of io/validate.h: it is about this config
    throw ConfigError(e.what());
  }
}

// Finds the first number of a section (or of its subsections) that is NaN (a figure nobody
// gave); `first` is its dotted name within the section.
struct UnsetFinder {
  std::string prefix;
  std::string first;
  void Note(const char* name, double v) {
    if (std::isnan(v) && first.empty()) first = prefix + name;
  }
  void operator()(const char* name, double& v, double, double, const char*) { Note(name, v); }
  template <size_t N>
  void operator()(const char* name, std::array<double, N>& v, double, double, const char*) {
    for (double x : v) Note(name, x);
  }
  void operator()(const char*, std::string&, std::initializer_list<const char*>) {}
  template <class S>
  void section(const char* name, S& sub) {
    UnsetFinder inner{prefix + name + ".", ""};
    sub.visit(inner);
    if (first.empty()) first = inner.first;
  }
};

}  // namespace

// Every number of the robot section was given (by its robot.yaml or the user): a missing one
// is NaN (RobotParams::kUnset).
void CheckRobotLoaded(RobotParams robot, const std::string& file) {
  UnsetFinder unset;
  robot.visit(unset);
  if (!unset.first.empty())
    throw ConfigError(file + ": robot." + unset.first +
                      " is not given (regenerate the file: models/gen_robot.py " + robot.name +
                      ")");
}

std::string DefaultConfigPath() {
  return std::string(BBQ_SOURCE_DIR) + "/config/default.yaml";
}

Config LoadConfig(const std::string& path) {
  Config config;
  LoadInto(config, ReadTextFile(path, "config file"), path);
  return config;
}

Config LoadConfigFromString(const std::string& yaml, const std::string& name) {
  Config config;
  LoadInto(config, yaml, name);
  return config;
}

std::string RobotFolder(const std::string& name) {
  return std::string(BBQ_SOURCE_DIR) + "/models/" + name;
}

std::string SceneOf(const Config& config) {
  return config.sim.scene.empty() ? "models/" + config.robot.name + "/scene.xml" : config.sim.scene;
}

Config LoadConfigOrDefault(const std::string& path, const std::string& robot) {
  const std::string default_path = DefaultConfigPath();
  const std::string defaults = ReadTextFile(default_path, "config file");
  const std::string user = path.empty() ? std::string() : ReadTextFile(path, "config file");
  // Which robot: --robot, else the user's file's robot.name, else default.yaml's. The name is
  // one of RobotParams' words (checked where it is read), so it names a folder of models/.
  Config config;
  LoadInto(config, defaults, default_path);
  if (!user.empty()) {
    Config probe = config;
    LoadInto(probe, user, path);
    config.robot.name = probe.robot.name;
  }
  if (!robot.empty()) SetConfigValue(config, "robot.name", robot, "--robot");
  const std::string folder = RobotFolder(config.robot.name);
  // The description, then the robot's own choices over default.yaml, then the user's file.
  for (const char* file : {"/robot.yaml", "/tuning.yaml"}) {
    const std::string robot_path = folder + file;
    LoadInto(config, ReadTextFile(robot_path, "robot file"), robot_path);
  }
  const std::string name = config.robot.name;
  if (!user.empty()) LoadInto(config, user, path);
  config.robot.name = name;  // the robot chosen above: --robot outranks the file's robot.name
  CheckRobotLoaded(config.robot, folder + "/robot.yaml");
  return config;
}

std::string DumpConfig(const Config& config) {
  Config copy = config;
  YamlWriter w;
  copy.visit(w);
  return w.str();
}

NumberRange ConfigRange(const std::string& key) {
  Config config;
  NumberRange range;
  bool numeric = false;
  VisitKey(config, key, [&](auto& field, const auto&... rest) {
    using T = std::decay_t<decltype(field)>;
    if constexpr ((std::is_same_v<T, double> || std::is_same_v<T, int>)&&sizeof...(rest) == 3) {
      const auto decl = std::forward_as_tuple(rest...);
      range = NumberRange{static_cast<double>(std::get<0>(decl)),
                          static_cast<double>(std::get<1>(decl)), std::get<2>(decl),
                          std::is_same_v<T, int>};
      numeric = true;
    }
  });
  if (!numeric) throw std::logic_error("config: '" + key + "' is not a number");
  return range;
}

void SetConfigValue(Config& config, const std::string& key, const std::string& text,
                    const std::string& source) {
  bool scalar = false;
  VisitKey(config, key, [&](auto& field, const auto&... rest) {
    using T = std::decay_t<decltype(field)>;
    constexpr size_t kRest = sizeof...(rest);
    if constexpr ((std::is_same_v<T, double> || std::is_same_v<T, int>)&&kRest == 3) {
      const auto decl = std::forward_as_tuple(rest...);
      const NumberRange range{static_cast<double>(std::get<0>(decl)),
                              static_cast<double>(std::get<1>(decl)), std::get<2>(decl),
                              std::is_same_v<T, int>};
      field = static_cast<T>(ParseNumber(text, source, range));
      scalar = true;
    } else if constexpr (std::is_same_v<T, std::string> && kRest == 1) {
      field = CheckChoice(text, source, std::get<0>(std::forward_as_tuple(rest...)));
      scalar = true;
    } else if constexpr (std::is_same_v<T, std::string> && kRest == 0) {
      field = text;
      scalar = true;
    } else if constexpr (std::is_same_v<T, bool>) {
      field = CheckChoice(text, source, {"true", "false"}) == "true";
      scalar = true;
    }
  });
  if (!scalar) throw std::logic_error("config: '" + key + "' cannot be set from one value");
}

}  // namespace bbq
