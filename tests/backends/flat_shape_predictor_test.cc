// The flat evaluator must reproduce dlib::shape_predictor (which rounds to whole pixels).

#include "backends/dlib/flat_shape_predictor.h"

#include <doctest/doctest.h>

#include <dlib/image_processing.h>

#include <cstring>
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
  int compared = 0, rounded_differently = 0;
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
        // dlib's points are the unrounded ones rounded (dlib::point from a double vector).
        const dlib::point rounded(dlib::vector<double, 2>(ours(p, 0), ours(p, 1)));
        if (rounded != theirs.part(static_cast<unsigned long>(p))) ++rounded_differently;
        sum_abs += dx + dy;
        max_abs = std::max({max_abs, dx, dy});
        compared += 2;
      }
    }
  }
  MESSAGE("flat vs dlib over " << compared << " coordinates: mean |diff| " << sum_abs / compared << " px, max " << max_abs);
  CHECK(max_abs <= 0.5 + 1e-3);  // dlib rounds to the nearest pixel; nothing else differs
  // Every tree chose the same leaf: rounded as dlib rounds, the points are dlib's exactly.
  CHECK(rounded_differently == 0);
  CHECK(sum_abs / compared < 0.35);
}

TEST_CASE("a stream that is not a shape predictor throws") {
  std::istringstream junk("definitely not a model");
  FlatShapePredictor flat;
  CHECK_THROWS(flat.Load(junk));
}

namespace {

// `bytes` written to a file in `folder` and mapped, as the model cache maps it.
std::shared_ptr<const MappedFile> MapBytes(const std::string& folder, const std::string& bytes) {
  const std::string path = folder + "/model.flat";
  std::ofstream(path, std::ios::binary) << bytes;
  auto file = MappedFile::Open(path);
  REQUIRE(file);
  return file;
}

std::string LoadFlatError(const std::string& folder, const std::string& bytes, const std::string& sha) {
  FlatShapePredictor flat;
  try {
    flat.LoadFlat(MapBytes(folder, bytes), sha);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("the flat form maps back to the same predictor, and a damaged one is refused") {
  std::ifstream in(kModel, std::ios::binary);
  REQUIRE(in);
  FlatShapePredictor parsed;
  parsed.Load(in);
  const std::string sha(64, 'a');
  const std::string bytes = parsed.SerializeFlat(sha);
  const std::string folder = testing::FreshDir("flat_shape_predictor");
  FlatShapePredictor mapped;
  mapped.LoadFlat(MapBytes(folder, bytes), sha);
  CHECK(mapped.num_parts() == 68);

  const cv::Mat photo = cv::imread(testing::GraceHopperPhoto());
  const dlib::cv_image<dlib::bgr_pixel> view(photo);
  for (int shift = -20; shift <= 20; shift += 20) {
    const dlib::rectangle box(130 + shift, 110, 410 + shift, 390 - shift);
    const Points a = parsed.Predict(view, box), b = mapped.Predict(view, box);
    CHECK((a - b).cwiseAbs().maxCoeff() == 0.0);  // the same floats summed in the same order
  }

  CHECK(LoadFlatError(folder, bytes, std::string(64, 'b')) == "flat shape predictor made from another model");
  CHECK(LoadFlatError(folder, "junk", sha) == "flat shape predictor truncated");
  CHECK(LoadFlatError(folder, bytes.substr(0, bytes.size() - 4), sha) == "flat shape predictor truncated");
  CHECK(LoadFlatError(folder, bytes + "x", sha) == "flat shape predictor has trailing bytes");
  std::string wrong_magic = bytes;
  wrong_magic[0] = 'H';
  CHECK(LoadFlatError(folder, wrong_magic, sha) == "not a flat shape predictor");
  // The first cascade's first split compares feature pixels; point it past the last one.
  // Layout (64-byte aligned arrays): header (112 bytes), the initial shape at 128 (136
  // floats, to 672), the first cascade's counts at 704 (features first), its anchors at 768
  // (4 bytes each), their offsets (8 bytes each), then the splits' first feature pixels.
  auto aligned = [](size_t offset) { return (offset + 63) / 64 * 64; };
  uint64_t features = 0;
  std::memcpy(&features, bytes.data() + 704, sizeof(features));
  CHECK(features > 0);
  const size_t first_split = aligned(aligned(768 + 4 * features) + 8 * features);
  std::string bad_split = bytes;
  const auto beyond = static_cast<uint32_t>(features);
  std::memcpy(bad_split.data() + first_split, &beyond, sizeof(beyond));
  CHECK(LoadFlatError(folder, bad_split, sha) == "flat shape predictor split out of range");
  CHECK_THROWS_AS(parsed.SerializeFlat("short"), std::runtime_error);
}
