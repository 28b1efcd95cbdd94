#include "cli/json_file.h"

#include <fstream>

#include "framework/util/atomic_file.h"
#include "framework/util/errors.h"

namespace hemiface::cli {

void WriteJsonFile(const nlohmann::json& j, const std::string& path) { WriteFileAtomically(path, j.dump(2) + "\n"); }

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
