// The flat evaluator must reproduce dlib::shape_predictor (which rounds to whole pixels).

#include "backends/dlib/flat_shape_predictor.h"

#include <doctest/doctest.h>

#include <dlib/image_processing.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "tests/support/test_support.h"

using namespace hemiface;

namespace {
const char* kModel = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
}

TEST_CASE("same landmarks as dlib::shape_predictor, before dlib's rounding") {
  std::ifstream in(kModel, std::ios::binary);
  REQUIRE(in);
  FlatShapePredictor flat;
  flat.Load(in);
  CHECK(flat.num_parts() == 68);
  dlib::shape_predictor reference;
  dlib::deserialize(kModel) >> reference;

  const cv::Mat photo = cv::imread(testing::GraceHopperPhoto());
  cv::Mat rotated;
  cv::warpAffine(photo, rotated, cv::getRotationMatrix2D(cv::Point2f(270, 250), 12, 1.0), photo.size());
  int compared = 0;
  double sum_abs = 0, max_abs = 0;
  for (const cv::Mat* image : {&photo, static_cast<const cv::Mat*>(&rotated)}) {
    const dlib::cv_image<dlib::bgr_pixel> view(*image);
    for (int shift = -20; shift <= 20; shift += 10) {
      const dlib::rectangle box(130 + shift, 110, 410 + shift, 390 - shift);
      const Points ours = flat.Predict(view, box);
      const dlib::full_object_detection theirs = reference(view, box);
      for (int p = 0; p < 68; ++p) {
        const double dx = std::abs(ours(p, 0) - theirs.part(static_cast<unsigned long>(p)).x());
        const double dy = std::abs(ours(p, 1) - theirs.part(static_cast<unsigned long>(p)).y());
        sum_abs += dx + dy;
        max_abs = std::max({max_abs, dx, dy});
        compared += 2;
      }
    }
  }
  MESSAGE("flat vs dlib over " << compared << " coordinates: mean |diff| " << sum_abs / compared << " px, max " << max_abs);
  CHECK(max_abs <= 0.5 + 1e-3);  // dlib rounds to the nearest pixel; nothing else differs
  CHECK(sum_abs / compared < 0.35);
}

TEST_CASE("a stream that is not a shape predictor throws") {
  std::istringstream junk("definitely not a model");
  FlatShapePredictor flat;
  CHECK_THROWS(flat.Load(junk));
}
