#include "cli/json_file.h"

#include <filesystem>
#include <fstream>

#include "framework/errors.h"

namespace hemiface::cli {

void WriteJsonFile(const nlohmann::json& j, const std::string& path) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary);
    out << j.dump(2) << "\n";
    if (!out) throw Error(ErrorKind::kOutput, "cannot write '" + path + "'");
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) throw Error(ErrorKind::kOutput, "cannot write '" + path + "': " + ec.message());
}

nlohmann::json ReadJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorKind::kInput, "cannot read '" + path + "'");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    throw Error(ErrorKind::kData, "'" + path + "' is not valid JSON");
  }
}

}  // namespace hemiface::cli
