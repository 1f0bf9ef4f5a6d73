// Reading a whole input file (a config, a case file) with the errors the command line maps to
// exit 3 (io/errors.h).
#pragma once

#include <string>

namespace bbq {

// The bytes of `path`. Throws IoError "<path>: cannot read the <what>: <reason>" if it is a
// folder, cannot be opened or fails while being read.
std::string ReadTextFile(const std::string& path, const std::string& what);

}  // namespace bbq
