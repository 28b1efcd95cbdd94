// libFuzzer target: landmark scheme files (framework/geometry/landmark_scheme, LoadLandmarkScheme),
// and the tables a loaded scheme derives (MirrorPartners, RegionNames).
// Error is the expected outcome of bad input; anything else escaping is a finding.

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "framework/geometry/landmark_scheme.h"
#include "framework/util/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const hemiface::LandmarkScheme scheme = hemiface::LoadLandmarkScheme(in, "fuzz.json");
    scheme.MirrorPartners();
    scheme.RegionNames();
  } catch (const hemiface::Error&) {
  }
  return 0;
}
