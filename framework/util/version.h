#pragma once

namespace hemiface {

// The hemiface version, written into every summary.json.
constexpr const char* kVersion = "0.1.0";

}  // namespace hemiface
