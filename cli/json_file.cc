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

}  // namespace hemiface::cli
