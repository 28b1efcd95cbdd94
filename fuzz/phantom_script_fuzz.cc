// libFuzzer target: phantom scripts (framework/phantom, ParsePhantomScript), then what a
// parsed script drives: the frame count, the state at the first, middle and last frame and
// the displacement of that state's expression on the iBUG 68 reference face.
// Error is the expected outcome of bad input; anything else escaping is a finding.

#include <cstddef>
#include <cstdint>
#include <string>

#include "framework/geometry/landmark_scheme.h"
#include "framework/phantom/phantom_2d.h"
#include "framework/util/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const hemiface::Points neutral = hemiface::LandmarkScheme::IBug68().reference_shape * 100.0;
  try {
    const hemiface::PhantomScript script =
        hemiface::ParsePhantomScript(std::string(reinterpret_cast<const char*>(data), size), "fuzz.txt");
    const int64_t frames = script.FrameCount();
    for (const int64_t frame : {int64_t{0}, frames / 2, frames - 1}) {
      const hemiface::PhantomState state = hemiface::PhantomStateAt(script, frame);
      hemiface::PhantomDisplacement(neutral, state.expression, state.amount_left, state.amount_right);
    }
  } catch (const hemiface::Error&) {
  }
  return 0;
}
