// libFuzzer target: iBUG .pts landmark files (framework/io/pts_io, ReadPts).
// Error is the expected outcome of bad input; anything else escaping is a finding.

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "framework/io/pts_io.h"
#include "framework/util/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (const int expected_points : {-1, 68}) {
    std::istringstream in(text);
    try {
      hemiface::ReadPts(in, "fuzz.pts", expected_points);
    } catch (const hemiface::Error&) {
    }
  }
  return 0;
}
