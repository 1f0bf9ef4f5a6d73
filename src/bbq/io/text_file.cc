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

}  // namespace bbq
