// Reading a whole input file (a config, a case file, a JSON summary) with the errors the command
// line maps to exit 3 (io/errors.h).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace bbq {

// The bytes of `path`. Throws IoError "<path>: cannot read the <what>: <reason>" if it is a
// folder, cannot be opened or fails while being read.
std::string ReadTextFile(const std::string& path, const std::string& what);

// ReadTextFile parsed as one JSON object (a summary.json, a manifest.json). Throws IoError as
// ReadTextFile, UsageError "<path>: the <what> is not valid JSON" / "... is not a JSON object".
nlohmann::json ReadJsonObject(const std::string& path, const std::string& what);
// The same for text already read from `path`.
nlohmann::json ParseJsonObject(const std::string& text, const std::string& path,
                               const std::string& what);

}  // namespace bbq
