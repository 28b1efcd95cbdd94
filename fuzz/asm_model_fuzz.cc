// libFuzzer target: ASM model files (backends/asm, AsmModel::Load), then the crop pyramid
// the loaded model makes of a small image and, for a model with the learnt search, a fit
// by its cascade (whatever its weights).
// Error is the expected outcome of bad input; anything else escaping is a finding.

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include <opencv2/core.hpp>

#include "backends/asm/asm_fitter.h"
#include "backends/asm/asm_model.h"
#include "framework/util/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const hemiface::AsmModel model = hemiface::AsmModel::Load(in, "ibug68");
    const cv::Mat image(48, 48, CV_8UC1, cv::Scalar(128));
    const hemiface::Points start =
        model.shape_model().mean() * 10.0 + hemiface::Points::Constant(model.shape_model().num_points(), 2, 24.0);
    model.Crop(image, start);
    if (model.regression()) hemiface::FitAsm(model, image, start);
  } catch (const hemiface::Error&) {
  }
  return 0;
}
