#pragma once
#include <nlohmann/json.hpp>
#include <string>

namespace hemiface::cli {

// Writes `j` to `path` with WriteFileAtomically (framework/util/atomic_file.h), so a reader or a
// kill never sees a half-written file. Throws Error(kOutput).
void WriteJsonFile(const nlohmann::json& j, const std::string& path);

// Reads the JSON file at `path`: Error(kInput) if it cannot be opened, Error(kData) if it
// is not valid JSON.
nlohmann::json ReadJsonFile(const std::string& path);

}  // namespace hemiface::cli
