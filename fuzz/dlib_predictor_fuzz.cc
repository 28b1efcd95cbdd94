// libFuzzer target: dlib shape predictor files as the dlib backend reads them
// (backends/dlib, FlatShapePredictor::Load), then a prediction on a small image. Its documented failures are
// dlib::serialization_error and std::runtime_error (hemiface::Error is one), which the dlib
// tracker turns into Error(kModel); anything else escaping (std::bad_alloc,
// std::length_error) is a finding.

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include <dlib/serialize.h>
#include <opencv2/core.hpp>

#include "backends/dlib/flat_shape_predictor.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    hemiface::FlatShapePredictor predictor;
    predictor.Load(in);
    const cv::Mat image(48, 48, CV_8UC3, cv::Scalar(90, 128, 160));
    predictor.Predict(dlib::cv_image<dlib::bgr_pixel>(image), dlib::rectangle(8, 8, 40, 40));
  } catch (const dlib::serialization_error&) {
  } catch (const std::runtime_error&) {
  }
  return 0;
}
