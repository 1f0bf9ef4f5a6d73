#include "bbq/io/text_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "bbq/io/errors.h"

namespace bbq {

std::string ReadTextFile(const std::string& path, const std::string& what) {
  const std::string prefix = path + ": cannot read the " + what + ": ";
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IoError(prefix + "it is a directory");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw IoError(prefix + std::strerror(errno));
  std::stringstream s;
  s << f.rdbuf();
  if (f.bad()) throw IoError(prefix + "read error");
  return s.str();
}

nlohmann::json ReadJsonObject(const std::string& path, const std::string& what) {
  return ParseJsonObject(ReadTextFile(path, what), path, what);
}

nlohmann::json ParseJsonObject(const std::string& text, const std::string& path,
                               const std::string& what) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) throw UsageError(path + ": the " + what + " is not valid JSON");
  if (!j.is_object()) throw UsageError(path + ": the " + what + " is not a JSON object");
  return j;
}

}  // namespace bbq
