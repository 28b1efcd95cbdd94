#pragma once
#include <string>

namespace hemiface {

// The current UTC time as ISO 8601, e.g. "2026-12-13T22:31:29Z".
std::string NowIso8601();

}  // namespace hemiface
