#pragma once
#include <nlohmann/json.hpp>
#include <string>

namespace hemiface::cli {

// Writes `j` to `path` through a temporary file and a rename, so a reader never sees a half
// written file. Throws Error(kOutput).
void WriteJsonFile(const nlohmann::json& j, const std::string& path);

// Reads the JSON file at `path`: Error(kInput) if it cannot be opened, Error(kData) if it
// is not valid JSON.
nlohmann::json ReadJsonFile(const std::string& path);

}  // namespace hemiface::cli
