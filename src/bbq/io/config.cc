#include "bbq/io/config.h"

#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <type_traits>
#include <vector>

namespace bbq {
namespace {

std::string FormatNumber(double x) {
  std::ostringstream s;
  s.precision(10);
  s << x;
  return s.str();
}

// Reads values from a YAML mapping into a struct through its visit() member.
class YamlReader {
 public:
  YamlReader(const YAML::Node& node, std::string file, std::string prefix)
      : node_(node), file_(std::move(file)), prefix_(std::move(prefix)) {}

  template <class T>
  void operator()(const char* name, T& field, double lo, double hi, const char* unit) {
    const YAML::Node n = Take(name);
    if (!n) return;
    if constexpr (std::is_same_v<T, double> || std::is_same_v<T, int>) {
      field = ReadScalar<T>(n, name);
      Check(name, static_cast<double>(field), lo, hi, unit);
    } else {  // std::array<double, N>
      if (!n.IsSequence() || n.size() != field.size())
        Fail(name, Dump(n), "a list of " + std::to_string(field.size()) + " numbers");
      for (size_t i = 0; i < field.size(); ++i) {
        field[i] = ReadScalar<double>(n[i], name);
        Check(name, field[i], lo, hi, unit);
      }
    }
  }
  void operator()(const char* name, bool& field) {
    const YAML::Node n = Take(name);
    if (!n) return;
    try {
      field = n.as<bool>();
    } catch (const YAML::Exception&) {
      Fail(name, Dump(n), "true or false");
    }
  }
  void operator()(const char* name, std::string& field) {
    const YAML::Node n = Take(name);
    if (!n) return;
    if (!n.IsScalar()) Fail(name, Dump(n), "a string");
    field = n.as<std::string>();
  }
  template <class S>
  void section(const char* name, S& sub) {
    const YAML::Node n = Take(name);
    if (!n) return;
    if (!n.IsMap()) Fail(name, Dump(n), "a mapping of keys");
    YamlReader reader(n, file_, prefix_ + name + ".");
    sub.visit(reader);
    reader.RejectUnknown();
  }

  void RejectUnknown() const {
    if (!node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (!seen_.count(key))
        throw ConfigError(file_ + ": unknown key '" + prefix_ + key + "'");
    }
  }

 private:
  YAML::Node Take(const char* name) {
    seen_.insert(name);
    if (!node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    YAML::Node n = node_[name];
    if (!n.IsDefined() || n.IsNull()) return YAML::Node(YAML::NodeType::Undefined);
    return n;
  }
  template <class T>
  T ReadScalar(const YAML::Node& n, const char* name) const {
    if (!n.IsScalar()) Fail(name, Dump(n), std::is_same_v<T, int> ? "an integer" : "a number");
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      Fail(name, n.Scalar(), std::is_same_v<T, int> ? "an integer" : "a number");
    }
  }
  void Check(const char* name, double x, double lo, double hi, const char* unit) const {
    if (!(x >= lo && x <= hi))
      Fail(name, FormatNumber(x),
           "[" + FormatNumber(lo) + ", " + FormatNumber(hi) + "] " + unit);
  }
  [[noreturn]] void Fail(const char* name, const std::string& value,
                         const std::string& allowed) const {
    throw ConfigError(file_ + ": " + prefix_ + name + " = " + value + " is invalid; allowed: " +
                      allowed);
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
  template <class T>
  void operator()(const char* name, T& field, double lo, double hi, const char* unit) {
    std::string value;
    if constexpr (std::is_same_v<T, double> || std::is_same_v<T, int>) {
      value = FormatNumber(field);
    } else {
      value = "[";
      for (size_t i = 0; i < field.size(); ++i) value += (i ? ", " : "") + FormatNumber(field[i]);
      value += "]";
    }
    Line(name, value, std::string("# ") + unit + ", [" + FormatNumber(lo) + ", " +
                          FormatNumber(hi) + "]");
  }
  void operator()(const char* name, bool& field) { Line(name, field ? "true" : "false", ""); }
  void operator()(const char* name, std::string& field) { Line(name, "\"" + field + "\"", ""); }
  template <class S>
  void section(const char* name, S& sub) {
    out_ << std::string(indent_, ' ') << name << ":\n";
    YamlWriter w(indent_ + 2);
    sub.visit(w);
    out_ << w.str();
  }
  std::string str() const { return out_.str(); }

 private:
  void Line(const char* name, const std::string& value, const std::string& comment) {
    std::string s = std::string(indent_, ' ') + name + ": " + value;
    if (!comment.empty()) s += std::string(std::max<int>(1, 44 - int(s.size())), ' ') + comment;
    out_ << s << "\n";
  }
  int indent_;
  std::ostringstream out_;
};

void LoadInto(Config& config, const YAML::Node& root, const std::string& name) {
  if (!root.IsDefined() || root.IsNull()) return;
  if (!root.IsMap()) throw ConfigError(name + ": the top level must be a mapping of sections");
  YamlReader reader(root, name, "");
  config.visit(reader);
  reader.RejectUnknown();
}

YAML::Node ParseFile(const std::string& path) {
  if (!std::filesystem::exists(path)) throw ConfigError(path + ": config file not found");
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ": YAML syntax error: " + e.what());
  }
}

}  // namespace

std::string DefaultConfigPath() { return std::string(BBQ_SOURCE_DIR) + "/config/default.yaml"; }

Config LoadConfig(const std::string& path) {
  Config config;
  LoadInto(config, ParseFile(path), path);
  return config;
}

Config LoadConfigFromString(const std::string& yaml, const std::string& name) {
  Config config;
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name + ": YAML syntax error: " + e.what());
  }
  LoadInto(config, root, name);
  return config;
}

Config LoadConfigOrDefault(const std::string& path) {
  Config config = LoadConfig(DefaultConfigPath());
  if (!path.empty()) LoadInto(config, ParseFile(path), path);
  return config;
}

std::string DumpConfig(const Config& config) {
  Config copy = config;
  YamlWriter w;
  copy.visit(w);
  return w.str();
}

}  // namespace bbq
