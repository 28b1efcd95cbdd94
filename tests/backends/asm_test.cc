// The ASM: profiles and contour normals, model file round trip and its errors, and the
// search on faces with exactly known landmarks (phantom frames of the packaged photo), along
// the profiles and by the learnt regression cascade.

#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "backends/aam/aam_model.h"
#include "backends/asm/asm_fitter.h"
#include "backends/asm/asm_model.h"
#include "backends/asm/regression_search.h"
#include "framework/geometry/procrustes.h"
#include "framework/util/errors.h"
#include "tests/support/model_files.h"
#include "tests/support/phantom_faces.h"
#include "tests/support/test_support.h"

namespace hemiface {
namespace {

using testing::PhantomFaces;
constexpr auto Pose = testing::PhantomPose;

const AsmModel& Model() {
  static const AsmModel model = [] {
    const PhantomFaces faces = testing::PhantomTrainingFaces();
    return AsmModel::Train(faces.images, faces.shapes, LandmarkScheme::IBug68(), FaceBoxRelation());
  }();
  return model;
}

// The same faces with the learnt search (3 stages; 6 starts around the box and 4 near the
// truth per face).
const AsmModel& RegressionModel() {
  static const AsmModel model = [] {
    const PhantomFaces faces = testing::PhantomTrainingFaces();
    AsmTrainingOptions options;
    options.fitter = "regression";
    options.regression.stages = 3;
    options.regression.box_samples = 6;
    options.regression.near_samples = 4;
    return AsmModel::Train(faces.images, faces.shapes, LandmarkScheme::IBug68(), FaceBoxRelation(), options);
  }();
  return model;
}

double MeanError(const Points& a, const Points& b) { return (a - b).rowwise().norm().mean(); }

// The true shape moved 4 px, turned 3 degrees and scaled by 1.05 about its centre (the
// photo's inter-ocular distance is ~100 px).
Points Displaced(const Points& truth) {
  const Eigen::Vector2d c = Centroid(truth);
  const Points centred = truth.rowwise() - c.transpose();
  return testing::SimilarityTransformed(centred, 3.0 * M_PI / 180.0, 1.05, c.x() + 4, c.y() - 3);
}

// `loaded` (a model read back from `model`'s file) fits a phantom face exactly as `model` does.
void CheckSameFit(const AsmModel& model, const AsmModel& loaded) {
  const PhantomFaces test = testing::RenderPhantomFaces({Pose(PhantomExpression::kBrow, PhantomSide::kLeft, 0.5, 0, 1, 2)});
  const Points start = Displaced(test.shapes[0]);
  const AsmFitResult a = FitAsm(model, test.images[0], start);
  const AsmFitResult b = FitAsm(loaded, test.images[0], start);
  CHECK((a.shape - b.shape).cwiseAbs().maxCoeff() == 0.0);
  CHECK(a.distance == b.distance);
}

std::string Saved(const AsmModel& model) { return testing::SavedBytes(model); }

std::string LoadError(const std::string& bytes, const std::string& scheme) {
  return testing::LoadError<AsmModel>(bytes, scheme);
}

TEST_CASE("profiles are central differences along the normal") {
  // I(x, y) = 2x + 100: along the normal (1, 0) every value is I(t + 1) - I(t - 1) = 4;
  // along (0, 1) every value is 0.
  cv::Mat ramp(40, 60, CV_32F);
  for (int y = 0; y < ramp.rows; ++y)
    for (int x = 0; x < ramp.cols; ++x) ramp.at<float>(y, x) = static_cast<float>(2 * x + 100);
  float along[9], across[9];
  AsmModel::SampleProfile(ramp, Eigen::RowVector2d(30.3, 20), Eigen::RowVector2d(1, 0), 9, along);
  AsmModel::SampleProfile(ramp, Eigen::RowVector2d(30.3, 20), Eigen::RowVector2d(0, 1), 9, across);
  for (int j = 0; j < 9; ++j) {
    CHECK(along[j] == doctest::Approx(4.0f));
    CHECK(across[j] == doctest::Approx(0.0f));
  }
}

TEST_CASE("every landmark has two contour neighbours and a unit normal; chin and nose tip search vertically") {
  const std::vector<ContourNeighbours> n = IBug68ContourNeighbours();
  REQUIRE(n.size() == 68);
  for (const ContourNeighbours& c : n) {
    CHECK(c.previous >= 0);
    CHECK(c.next < 68);
    CHECK(c.previous != c.next);
  }
  CHECK(n[36].previous == 41);  // the eyes and lips are closed contours
  CHECK(n[67].next == 60);
  CHECK(n[0].previous == 0);    // the jaw is open
  const auto normals = Model().Normals(testing::RealFace68());
  CHECK((normals.rowwise().norm().array() - 1.0).abs().maxCoeff() < 1e-9);
  CHECK(std::abs(normals(8, 1)) > 0.95);   // chin: across the jaw line, i.e. vertical
  CHECK(std::abs(normals(30, 1)) > 0.95);  // nose tip: along the nose
  CHECK(std::abs(normals(0, 0)) > 0.8);    // the jaw's top on the subject's right: horizontal
}

TEST_CASE("an ASM trained on 12 faces has a profile model per landmark and level") {
  const AsmModel& model = Model();
  CHECK(model.num_training_images() == 12);
  CHECK(model.shape_model().num_modes() >= 3);
  REQUIRE(model.levels().size() == 3);
  const int d = model.profile_length();
  CHECK(d == 17);
  for (const AsmLevel& level : model.levels()) {
    CHECK(level.profile_mean.rows() == d);
    CHECK(level.profile_mean.cols() == 68);
    CHECK(level.profile_inverse_covariance.cols() == 68 * d);
    // Each inverse covariance is symmetric positive definite (shrinkage makes it so even
    // with 12 faces for 17 values).
    for (int i = 0; i < 68; i += 7) {
      const Eigen::MatrixXd block = level.profile_inverse_covariance.middleCols(i * d, d).cast<double>();
      CHECK((block - block.transpose()).cwiseAbs().maxCoeff() < 1e-3 * block.cwiseAbs().maxCoeff());
      CHECK(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(block).eigenvalues().minCoeff() > 0);
    }
    CHECK(level.distance_median > 0);
    CHECK(level.distance_p95 >= level.distance_median);
  }
}

TEST_CASE("profiles at the true landmarks fit their models better than profiles beside them") {
  const AsmModel& model = Model();
  const PhantomFaces test = testing::RenderPhantomFaces({Pose(PhantomExpression::kSmile, PhantomSide::kLeft, 0.6, 0, 2, -1)});
  const FaceCrop crop = model.Crop(test.images[0], test.shapes[0]);
  const Points truth = crop.ToCrop(test.shapes[0]);
  const auto normals = model.Normals(truth);
  std::vector<float> profile(static_cast<size_t>(model.profile_length()));
  double at_truth = 0, beside = 0;
  for (int i = 0; i < 68; ++i) {
    AsmModel::SampleProfile(crop.levels[0], truth.row(i), normals.row(i), model.profile_length(), profile.data());
    at_truth += model.Distance(0, i, profile.data());
    AsmModel::SampleProfile(crop.levels[0], truth.row(i) + 3 * normals.row(i), normals.row(i), model.profile_length(),
                            profile.data());
    beside += model.Distance(0, i, profile.data());
  }
  MESSAGE("mean profile distance at the truth " << at_truth / 68 << ", 3 px along the normal " << beside / 68);
  CHECK(at_truth * 2 < beside);
}

TEST_CASE("the ASM model file round-trips exactly") {
  const AsmModel& model = Model();
  const std::string bytes = Saved(model);
  std::istringstream in(bytes);
  const AsmModel loaded = AsmModel::Load(in, "ibug68");
  CHECK(Saved(loaded) == bytes);
  CHECK(loaded.profile_length() == model.profile_length());
  CHECK(loaded.crop_layout().size(0) == model.crop_layout().size(0));
  for (size_t l = 0; l < model.levels().size(); ++l) {
    CHECK(loaded.levels()[l].profile_mean == model.levels()[l].profile_mean);
    CHECK(loaded.levels()[l].profile_inverse_covariance == model.levels()[l].profile_inverse_covariance);
    CHECK(loaded.levels()[l].distance_p95 == model.levels()[l].distance_p95);
  }
  CheckSameFit(model, loaded);
}

TEST_CASE("a damaged or foreign ASM model file is refused with the reason") {
  const std::string bytes = Saved(Model());
  CHECK(LoadError("not a model at all", "ibug68").find("not a hemiface ASM model (bad magic)") != std::string::npos);
  std::string wrong_version = bytes;
  wrong_version[4 + 18] = 9;  // the version follows the length-prefixed magic "hemiface-asm-model"
  CHECK(LoadError(wrong_version, "ibug68").find("ASM model format version 9") != std::string::npos);
  CHECK(LoadError(bytes, "other_scheme").find("scheme 'ibug68'") != std::string::npos);
  for (size_t cut : {bytes.size() / 50, bytes.size() / 3, bytes.size() - 3})
    CHECK(LoadError(bytes.substr(0, cut), "ibug68").find("truncated") != std::string::npos);
  // An AAM model is not an ASM model.
  const PhantomFaces faces = testing::PhantomTrainingFaces();
  AamTrainingOptions aam;
  aam.regression_images = 0;
  std::ostringstream aam_bytes;
  AamModel::Train(faces.images, faces.shapes, LandmarkScheme::IBug68(), FaceBoxRelation(), aam).Save(aam_bytes);
  CHECK(LoadError(aam_bytes.str(), "ibug68").find("bad magic") != std::string::npos);
  CHECK_THROWS_AS(AsmModel::Load(testing::FreshDir("asm_missing") + "/none.asm", "ibug68"), Error);
}

TEST_CASE("corrupt counts and shapes in ASM model files fail at once, without allocating for them") {
  const std::string bytes = Saved(Model());
  testing::CheckCorruptShapeModelRefused<AsmModel>(bytes);
}

TEST_CASE("the search brings a displaced start back onto unseen expressions") {
  using E = PhantomExpression;
  using S = PhantomSide;
  const PhantomFaces test = testing::RenderPhantomFaces(
      {Pose(E::kSmile, S::kRight, 0, 0.7, -3, 3), Pose(E::kEyeClose, S::kLeft, 0.6, 0, 2, 1), Pose(E::kBrow, S::kBoth, 0.5, 0.5, -1, -2)});
  for (size_t f = 0; f < test.images.size(); ++f) {
    CAPTURE(f);
    const Points& truth = test.shapes[f];
    const Points start = Displaced(truth);
    const double start_error = MeanError(start, truth);
    CHECK(start_error > 4.0);
    const AsmFitResult fit = FitAsm(Model(), test.images[f], start);
    const double start_distance = Model().ImageDistance(test.images[f], start);
    const double error = MeanError(fit.shape, truth);
    MESSAGE("mean point error " << start_error << " px -> " << error << " px, profile distance " << start_distance << " -> "
                                << fit.distance << ", iterations " << fit.iterations);
    CHECK(error < 1.5);
    // Phantom faces differ only by their warps, so 12 of them make sharp profile models: a
    // pixel off already costs a lot. The fit must still have cut the distance fivefold.
    CHECK(fit.distance * 5 < start_distance);
  }
}

TEST_CASE("the learnt search brings displaced starts and the box's start back onto unseen expressions") {
  using E = PhantomExpression;
  using S = PhantomSide;
  const AsmModel& model = RegressionModel();
  REQUIRE(model.regression() != nullptr);
  CHECK(model.regression()->num_stages() == 3);
  CHECK(model.regression()->num_training_samples() == 12 * 10);
  CHECK(model.regression()->last_update_p95() >= model.regression()->last_update_median());
  // The yardstick of its fits on held-out training faces is looser than the truth's.
  MESSAGE("profile distance p95 at the truth " << model.levels()[0].distance_p95 << ", at the learnt search's held-out fits "
                                               << model.distance_reference());
  CHECK(model.distance_reference() > model.levels()[0].distance_p95);
  CHECK(Model().distance_reference() == Model().levels()[0].distance_p95);
  const PhantomFaces test = testing::RenderPhantomFaces(
      {Pose(E::kSmile, S::kRight, 0, 0.7, -3, 3), Pose(E::kEyeClose, S::kLeft, 0.6, 0, 2, 1), Pose(E::kBrow, S::kBoth, 0.5, 0.5, -1, -2)});
  const FaceBoxRelation relation;
  for (size_t f = 0; f < test.images.size(); ++f) {
    CAPTURE(f);
    const Points& truth = test.shapes[f];
    const Points displaced = Displaced(truth);
    // The box the relation expects, moved 4 px right and 3 px down and 4% larger.
    FaceBox box = relation.Apply(truth);
    box.cx += 4;
    box.cy += 3;
    box.side *= 1.04;
    const Points boxed = relation.Place(box, model.shape_model().mean());
    for (const Points* start : {&displaced, &boxed}) {
      const double start_error = MeanError(*start, truth);
      CHECK(start_error > 3.0);
      const AsmFitResult fit = FitAsm(model, test.images[f], *start);
      const double error = MeanError(fit.shape, truth);
      MESSAGE("learnt search: mean point error " << start_error << " px -> " << error << " px, profile distance " << fit.distance);
      CHECK(error < 2.0);
      CHECK(error * 3 < start_error);
      CHECK(fit.iterations == 3);
      CHECK(std::isfinite(fit.distance));
      // No stages: the start itself.
      CHECK((model.regression()->Fit(test.images[f], *start, 0).shape - *start).cwiseAbs().maxCoeff() == 0.0);
    }
  }
}

// The truth with the smiling side's mouth corner and lips (48-67 of one side) pulled 40% of
// the way back to the neutral face's: a tracker's pull toward symmetry.
Points Pulled(const Points& truth, const Points& neutral) {
  Points start = truth;
  for (int i = 48; i < 68; ++i) start.row(i) += 0.4 * (neutral.row(i) - truth.row(i));
  return start;
}

TEST_CASE("a cascade trained from given starts (a tracker's landmarks pulled toward symmetry) moves such starts to the truth") {
  using E = PhantomExpression;
  using S = PhantomSide;
  const PhantomFaces neutral = testing::RenderPhantomFaces({Pose(E::kNeutral, S::kBoth, 0, 0, 0, 0)});
  const PhantomFaces faces = testing::RenderPhantomFaces(
      {Pose(E::kSmile, S::kLeft, 1, 0, 0, 0), Pose(E::kSmile, S::kRight, 0, 0.9, 2, -1), Pose(E::kSmile, S::kLeft, 0.6, 0, -2, 2),
       Pose(E::kSmile, S::kRight, 0, 0.5, 1, 1), Pose(E::kSmile, S::kBoth, 0.8, 0.8, -1, 0), Pose(E::kSmile, S::kLeft, 0.8, 0, 3, 0),
       Pose(E::kSmile, S::kRight, 0, 1, -3, 1), Pose(E::kNeutral, S::kBoth, 0, 0, 1, -2)});
  std::vector<RegressionSearch::Start> starts;
  std::mt19937 rng(3);
  for (size_t i = 0; i < faces.images.size(); ++i) {
    starts.push_back({i, Pulled(faces.shapes[i], neutral.shapes[0])});
    for (Points& near : RegressionSearch::NearStarts(starts.back().shape, 3, &rng)) starts.push_back({i, near});
  }
  const Points& mean = Model().shape_model().mean();
  const PhantomFaces test = testing::RenderPhantomFaces({Pose(E::kSmile, S::kLeft, 0.75, 0, 1, 2), Pose(E::kSmile, S::kRight, 0, 0.85, -2, 1)});
  for (const bool local : {false, true}) {
    CAPTURE(local);
    RegressionSearchOptions options;
    options.stages = 2;
    options.local = local;
    options.lambda = local ? 1 : 50;  // 32 samples for 73 features a point
    const RegressionSearch search = RegressionSearch::TrainFromStarts(faces.images, faces.shapes, starts, mean, options);
    CHECK(search.num_stages() == 2);
    CHECK(search.num_training_samples() == 8 * 4);
    for (size_t f = 0; f < test.images.size(); ++f) {
      const Points start = Pulled(test.shapes[f], neutral.shapes[0]);
      const Points fit = search.Fit(test.images[f], start).shape;
      const double before = MeanError(start.middleRows(48, 20), test.shapes[f].middleRows(48, 20));
      const double after = MeanError(fit.middleRows(48, 20), test.shapes[f].middleRows(48, 20));
      MESSAGE("mouth points' mean error " << before << " px -> " << after << " px");
      CHECK(before > 2.0);
      CHECK(after * 2 < before);
    }
  }
  RegressionSearchOptions options;
  CHECK_THROWS_WITH_AS(RegressionSearch::TrainFromStarts(faces.images, faces.shapes, {}, mean, options), "regression search: no training starts", Error);
  CHECK_THROWS_WITH_AS(RegressionSearch::TrainFromStarts(faces.images, faces.shapes, {{faces.images.size(), faces.shapes[0]}}, mean, options),
                       "regression search: a start names no image or has the wrong number of points", Error);
}

TEST_CASE("the learnt search sees every face upright and at one size: a turned, scaled image gives the turned, scaled fit") {
  const AsmModel& model = RegressionModel();
  const PhantomFaces test = testing::RenderPhantomFaces({Pose(PhantomExpression::kSmile, PhantomSide::kLeft, 0.8, 0, 1, -1)});
  const cv::Mat& image = test.images[0];
  const Points start = Displaced(test.shapes[0]);
  // The image turned by 12 degrees and scaled by 1.3 about its centre, and the start with it.
  const cv::Point2f centre(image.cols / 2.0f, image.rows / 2.0f);
  const cv::Mat m = cv::getRotationMatrix2D(centre, 12, 1.3);
  cv::Mat turned;
  cv::warpAffine(image, turned, m, cv::Size(image.cols * 3 / 2, image.rows * 3 / 2), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  auto transform = [&](const Points& p) {
    Points q(p.rows(), 2);
    for (Eigen::Index i = 0; i < p.rows(); ++i) {
      q(i, 0) = m.at<double>(0, 0) * p(i, 0) + m.at<double>(0, 1) * p(i, 1) + m.at<double>(0, 2);
      q(i, 1) = m.at<double>(1, 0) * p(i, 0) + m.at<double>(1, 1) * p(i, 1) + m.at<double>(1, 2);
    }
    return q;
  };
  const Points plain = model.regression()->Fit(image, start).shape;
  const Points on_turned = model.regression()->Fit(turned, transform(start)).shape;
  const double difference = MeanError(transform(plain), on_turned) / 1.3;
  MESSAGE("fit on the turned image vs the turned fit: " << difference << " px (of the original image)");
  CHECK(difference < 0.3);
  CHECK(MeanError(plain, test.shapes[0]) < 1.5);
}

TEST_CASE("an ASM model file with the learnt search round-trips exactly; version 1 files (profiles only) still load") {
  const AsmModel& model = RegressionModel();
  const std::string bytes = Saved(model);
  std::istringstream in(bytes);
  const AsmModel loaded = AsmModel::Load(in, "ibug68");
  REQUIRE(loaded.regression() != nullptr);
  CHECK(Saved(loaded) == bytes);
  CheckSameFit(model, loaded);

  // Version 1 is version 2 of a profiles model without the search kind at the end.
  const std::string profiles = Saved(Model());
  REQUIRE(profiles.size() > 4);
  std::string version1 = profiles.substr(0, profiles.size() - 4);
  version1[4 + 18] = 1;
  std::istringstream old_in(version1);
  const AsmModel old = AsmModel::Load(old_in, "ibug68");
  CHECK(old.regression() == nullptr);
  CHECK(Saved(old) == profiles);
}

TEST_CASE("a damaged learnt search in an ASM model file is refused with the reason") {
  const std::string profiles = Saved(Model());
  std::string unknown = profiles;
  testing::Put<int32_t>(&unknown, unknown.size() - 4, 7);
  CHECK(LoadError(unknown, "ibug68").find("unknown search kind 7") != std::string::npos);
  // The regression model's profiles part has the profiles model's size (same faces and
  // options): its search starts there.
  const std::string bytes = Saved(RegressionModel());
  const size_t search = profiles.size();
  int32_t kind = 0;
  std::memcpy(&kind, bytes.data() + search - 4, 4);
  REQUIRE(kind == 1);
  std::string bad_stages = bytes;
  testing::Put<int32_t>(&bad_stages, search, 0);
  CHECK(LoadError(bad_stages, "ibug68").find("bad regression search options") != std::string::npos);
  for (size_t cut : {search + 10, search + (bytes.size() - search) / 2, bytes.size() - 1})
    CHECK(LoadError(bytes.substr(0, cut), "ibug68").find("truncated") != std::string::npos);
}

TEST_CASE("ASM options and schemes are checked") {
  std::string error;
  CHECK(AsmTrainingOptions().Check(&error));
  CHECK(AsmFitOptions().Check(&error));
  AsmTrainingOptions bad;
  bad.profile_half_length = 0;
  CHECK_FALSE(bad.Check(&error));
  CHECK(error.find("profile_half_length") != std::string::npos);
  AsmFitOptions bad_fit;
  bad_fit.search_half_length = 50;
  CHECK_FALSE(bad_fit.Check(&error));
  CHECK(error.find("search_half_length") != std::string::npos);
  AsmTrainingOptions bad_search;
  bad_search.fitter = "bogus";
  CHECK_FALSE(bad_search.Check(&error));
  CHECK(error == "asm: --asm-fitter must be profiles or regression, not 'bogus'");
  bad_search.fitter = "regression";
  CHECK(bad_search.Check(&error));
  bad_search.regression.stages = 0;
  CHECK_FALSE(bad_search.Check(&error));
  CHECK(error == "asm: regression stages must be in [1, 10], got 0");
  CHECK(RegressionSearchOptions().Check(&error));
  const PhantomFaces faces = testing::PhantomTrainingFaces();
  LandmarkScheme other = LandmarkScheme::IBug68();
  other.name = "custom";
  try {
    AsmModel::Train(faces.images, faces.shapes, other, FaceBoxRelation());
    FAIL("a scheme without contours was accepted");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kData);
    CHECK(std::string(e.what()).find("no contour table for scheme 'custom'") != std::string::npos);
  }
}

}  // namespace
}  // namespace hemiface
