// The AAM: model file round trip and its errors, and both fitters on faces with exactly
// known landmarks (phantom frames of the packaged photo).

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>
#include <sstream>

#include "backends/aam/aam_fitter.h"
#include "backends/aam/aam_model.h"
#include "backends/common/model_tracking.h"
#include "framework/geometry/procrustes.h"
#include "framework/phantom/phantom_script.h"
#include "framework/util/errors.h"
#include "tests/support/model_files.h"
#include "tests/support/phantom_faces.h"
#include "tests/support/test_support.h"

namespace hemiface {
namespace {

using Faces = testing::PhantomFaces;
using testing::PhantomTrainingFaces;
using testing::RenderPhantomFaces;
constexpr auto State = testing::PhantomPose;

const AamModel& Model() {
  static const AamModel model = [] {
    const Faces faces = PhantomTrainingFaces();
    AamTrainingOptions options;
    return AamModel::Train(faces.images, faces.shapes, LandmarkScheme::IBug68(), FaceBoxRelation(), options);
  }();
  return model;
}

// The same faces with a texture of gradient orientations.
const AamModel& IgoModel() {
  static const AamModel model = [] {
    const Faces faces = PhantomTrainingFaces();
    AamTrainingOptions options;
    options.features = "igo";
    return AamModel::Train(faces.images, faces.shapes, LandmarkScheme::IBug68(), FaceBoxRelation(), options);
  }();
  return model;
}

double MeanError(const Points& a, const Points& b) { return (a - b).rowwise().norm().mean(); }

// Where the features kind lies in a version 2 AAM file: after the header (length-prefixed
// magic, int32 version, length-prefixed "ibug68"), the reference size and two int32 counts.
constexpr size_t kFeaturesOffset = 4 + 18 + 4 + 4 + 6 + 8 + 4 + 4;

std::string Saved(const AamModel& model) { return testing::SavedBytes(model); }

std::string LoadError(const std::string& bytes, const std::string& scheme) {
  return testing::LoadError<AamModel>(bytes, scheme);
}

TEST_CASE("an AAM trained on 12 faces has shape, texture and combined modes at every level") {
  const AamModel& model = Model();
  CHECK(model.num_training_images() == 12);
  CHECK(model.shape_model().num_modes() >= 3);
  REQUIRE(model.levels().size() == 3);
  for (const AamLevel& level : model.levels()) {
    CHECK(level.num_pixels() > 100);
    CHECK(level.texture_modes.cols() >= 2);
    CHECK(level.texture_modes.cols() <= 11);  // at most n - 1 modes
    // Orthonormal texture modes.
    const Eigen::MatrixXf gram = level.texture_modes.transpose() * level.texture_modes;
    CHECK((gram - Eigen::MatrixXf::Identity(gram.rows(), gram.cols())).cwiseAbs().maxCoeff() < 1e-4);
    CHECK(level.combined_modes.rows() == model.shape_model().num_modes() + level.texture_modes.cols());
    CHECK(level.regression.rows() == 4 + level.combined_modes.cols());
    CHECK(level.regression.cols() == level.num_pixels());
    CHECK(level.residual_median > 0);
    CHECK(level.residual_p95 >= level.residual_median);
  }
  // Each level has about 4x the pixels of the next.
  for (size_t l = 0; l + 1 < model.levels().size(); ++l)
    CHECK(model.levels()[l].num_pixels() == doctest::Approx(4 * model.levels()[l + 1].num_pixels()).epsilon(0.15));
}

TEST_CASE("the AAM model file round-trips exactly") {
  const AamModel& model = Model();
  const std::string bytes = Saved(model);
  std::istringstream in(bytes);
  const AamModel loaded = AamModel::Load(in, "ibug68");
  CHECK(Saved(loaded) == bytes);
  CHECK(loaded.triangles() == model.triangles());
  CHECK(loaded.box_relation().side == model.box_relation().side);
  for (size_t l = 0; l < model.levels().size(); ++l) {
    const AamLevel& a = model.levels()[l];
    const AamLevel& b = loaded.levels()[l];
    CHECK(a.pixel_index == b.pixel_index);
    CHECK(a.texture_mean == b.texture_mean);
    CHECK(a.texture_modes == b.texture_modes);
    CHECK(a.combined_modes == b.combined_modes);
    CHECK(a.regression == b.regression);
    CHECK(a.residual_p95 == b.residual_p95);
  }
  // The loaded model fits exactly as the trained one.
  const Faces test = RenderPhantomFaces({State(PhantomExpression::kSmile, PhantomSide::kLeft, 0.6, 0, 2, -1)});
  const Points start = test.shapes[0].rowwise() + Eigen::RowVector2d(3, -2);
  const Points a = CreateAamFitter("project-out", model)->Fit(test.images[0], start).shape;
  const Points b = CreateAamFitter("project-out", loaded)->Fit(test.images[0], start).shape;
  CHECK((a - b).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("a damaged or foreign AAM model file is refused with the reason") {
  const std::string bytes = Saved(Model());
  CHECK(LoadError("not a model at all", "ibug68").find("bad magic") != std::string::npos);
  std::string wrong_version = bytes;
  wrong_version[4 + 18] = 9;  // the version follows the length-prefixed magic "hemiface-aam-model"
  CHECK(LoadError(wrong_version, "ibug68").find("format version 9") != std::string::npos);
  CHECK(LoadError(bytes, "other_scheme").find("scheme 'ibug68'") != std::string::npos);
  for (size_t cut : {bytes.size() / 50, bytes.size() / 3, bytes.size() - 3})
    CHECK(LoadError(bytes.substr(0, cut), "ibug68").find("truncated") != std::string::npos);
  CHECK_THROWS_AS(AamModel::Load(testing::FreshDir("aam_missing") + "/none.aam", "ibug68"), Error);
}

TEST_CASE("corrupt counts and shapes in AAM model files fail at once, without allocating for them") {
  const std::string bytes = Saved(Model());
  testing::CheckCorruptShapeModelRefused<AamModel>(bytes);
  // Texture modes of the right height but 2^31 values in all (8 GB).
  const Eigen::Index pixels = Model().levels()[0].num_pixels();
  std::string wide = bytes;
  size_t mean = 0;
  for (size_t at = testing::ShapeModelCountsOffset(bytes); at + 16 <= wide.size() && !mean; ++at) {
    int64_t rows = 0, cols = 0;
    std::memcpy(&rows, wide.data() + at, 8);
    std::memcpy(&cols, wide.data() + at + 8, 8);
    if (rows == pixels && cols == 1) mean = at;
  }
  REQUIRE(mean > 0);
  testing::Put<int64_t>(&wide, mean + 16 + 4 * static_cast<size_t>(pixels) + 8, (int64_t{1} << 31) / pixels);
  CHECK(LoadError(wide, "ibug68").find("AAM model truncated in texture modes (") != std::string::npos);
}

TEST_CASE("both fitters bring a displaced start back onto an unseen expression") {
  // An expression mix not among the training faces, the start moved 4 px, turned 3 degrees
  // and scaled by 1.05 about the face centre (the photo's inter-ocular distance is ~100 px).
  const Faces test = RenderPhantomFaces({State(PhantomExpression::kSmile, PhantomSide::kRight, 0, 0.7, -3, 3)});
  const Points& truth = test.shapes[0];
  const Eigen::Vector2d c = Centroid(truth);
  const Points centred = truth.rowwise() - c.transpose();
  const Points start = testing::SimilarityTransformed(centred, 3.0 * M_PI / 180.0, 1.05, c.x() + 4, c.y() - 3);
  const double start_error = MeanError(start, truth);
  CHECK(start_error > 4.0);
  for (const char* name : kAamFitterNames) {
    CAPTURE(name);
    const AamFitResult fit = CreateAamFitter(name, Model())->Fit(test.images[0], start);
    const double error = MeanError(fit.shape, truth);
    MESSAGE(std::string(name) << ": mean point error " << start_error << " px -> " << error << " px, residual " << fit.residual
                  << ", iterations " << fit.iterations);
    CHECK(error < 1.0);
    CHECK(fit.residual < 3 * Model().levels()[0].residual_p95);
  }
}

TEST_CASE("an AAM of gradient orientations: unit vectors in two channels, both fitters on an unseen expression, exact round trip") {
  const AamModel& model = IgoModel();
  CHECK(model.features() == "igo");
  CHECK(model.num_channels() == 2);
  for (int l = 0; l < 3; ++l) {
    const AamLevel& level = model.levels()[static_cast<size_t>(l)];
    CHECK(level.texture_mean.size() == 2 * level.num_pixels());
    CHECK(level.texture_modes.rows() == 2 * level.num_pixels());
    CHECK(level.regression.cols() == 2 * level.num_pixels());
  }
  // The channels are the cosine and sine of the gradient's direction: (1, 0) on a ramp along x.
  cv::Mat ramp(40, 60, CV_32F);
  for (int y = 0; y < ramp.rows; ++y)
    for (int x = 0; x < ramp.cols; ++x) ramp.at<float>(y, x) = static_cast<float>(2 * x + 100);
  const AamModel::FeatureLevel channels = model.Features(ramp);
  REQUIRE(channels.size() == 2);
  CHECK(channels[0].at<float>(20, 30) == doctest::Approx(1.0f));
  CHECK(channels[1].at<float>(20, 30) == doctest::Approx(0.0f));
  CHECK(Model().Features(ramp).size() == 1);

  const Faces test = RenderPhantomFaces({State(PhantomExpression::kSmile, PhantomSide::kRight, 0, 0.7, -3, 3)});
  const Points& truth = test.shapes[0];
  const Eigen::Vector2d c = Centroid(truth);
  const Points start = testing::SimilarityTransformed(truth.rowwise() - c.transpose(), 3.0 * M_PI / 180.0, 1.05, c.x() + 4, c.y() - 3);
  for (const char* name : kAamFitterNames) {
    CAPTURE(name);
    const AamFitResult fit = CreateAamFitter(name, model)->Fit(test.images[0], start);
    const double error = MeanError(fit.shape, truth);
    MESSAGE(std::string(name) << " (igo): mean point error " << MeanError(start, truth) << " px -> " << error << " px, residual "
                              << fit.residual);
    CHECK(error < 1.5);
    CHECK(fit.residual < 3 * model.levels()[0].residual_p95);
  }
  const std::string bytes = Saved(model);
  std::istringstream in(bytes);
  const AamModel loaded = AamModel::Load(in, "ibug68");
  CHECK(loaded.features() == "igo");
  CHECK(Saved(loaded) == bytes);
  const Points a = CreateAamFitter("regression", model)->Fit(test.images[0], start).shape;
  const Points b = CreateAamFitter("regression", loaded)->Fit(test.images[0], start).shape;
  CHECK((a - b).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("version 1 AAM files (grey, before the features) still load; an unknown features kind is refused") {
  const std::string bytes = Saved(Model());
  int32_t features = -1;
  std::memcpy(&features, bytes.data() + kFeaturesOffset, 4);
  REQUIRE(features == 0);
  std::string version1 = bytes.substr(0, kFeaturesOffset) + bytes.substr(kFeaturesOffset + 4);
  version1[4 + 18] = 1;
  std::istringstream in(version1);
  const AamModel old = AamModel::Load(in, "ibug68");
  CHECK(old.features() == "grey");
  CHECK(Saved(old) == bytes);
  std::string unknown = bytes;
  testing::Put<int32_t>(&unknown, kFeaturesOffset, 5);
  CHECK(LoadError(unknown, "ibug68").find("unknown features 5") != std::string::npos);
  // An igo model's textures have two channels: read as grey they would not fit.
  std::string as_grey = Saved(IgoModel());
  testing::Put<int32_t>(&as_grey, kFeaturesOffset, 0);
  CHECK(LoadError(as_grey, "ibug68").find("bad size of texture mean") != std::string::npos);
}

TEST_CASE("fitter names and options are checked") {
  CHECK_THROWS_AS(CreateAamFitter("gradient-descent", Model()), Error);
  AamFitOptions bad;
  bad.max_iterations = 0;
  std::string error;
  CHECK_FALSE(bad.Check(&error));
  CHECK(error.find("max_iterations") != std::string::npos);
  CHECK(AamFitOptions().Check(&error));
  CHECK(AamTrainingOptions().Check(&error));
  AamTrainingOptions hog;
  hog.features = "hog";
  CHECK_FALSE(hog.Check(&error));
  CHECK(error == "aam: --aam-features must be grey or igo, not 'hog'");
  AamTrainingOptions no_regression;
  no_regression.regression_images = 0;
  const Faces faces = PhantomTrainingFaces();
  const AamModel model = AamModel::Train(faces.images, faces.shapes, LandmarkScheme::IBug68(), FaceBoxRelation(), no_regression);
  CHECK_FALSE(model.has_regression());
  CHECK_THROWS_AS(CreateAamFitter("regression", model), Error);
}

}  // namespace
}  // namespace hemiface

namespace hemiface {
namespace {

// A start tracker that finds the face on even frames only, always at `shape`.
class EvenFramesStart final : public Tracker {
 public:
  explicit EvenFramesStart(Points shape) : shape_(std::move(shape)) {}
  TrackResult Track(const Frame& frame) override {
    TrackResult r;
    if (frame.index % 2) {
      r.message = "no face detected";
      return r;
    }
    r.success = true;
    r.landmarks = Landmarks::AllVisible(shape_);
    return r;
  }
  const LandmarkScheme& scheme() const override { return scheme_; }
  nlohmann::json Describe() const override { return {{"name", "even frames"}}; }

 private:
  Points shape_;
  LandmarkScheme scheme_ = LandmarkScheme::IBug68();
};

}  // namespace

TEST_CASE("--init dlib's tracking: each frame fitted from the start tracker's landmarks; its misses and a bad fit say so") {
  const Faces faces = PhantomTrainingFaces();
  ModelTracking tracking(LandmarkScheme::IBug68(), ModelTrackingOptions::For(Model(), FaceDetectorOptions(), 10, 1.0, 8.0));
  tracking.StartFrom(std::make_unique<EvenFramesStart>(faces.shapes[0]), "dlib");
  CHECK(tracking.StartDescription()["name"] == "even frames");
  std::vector<Points> starts;
  auto fit = [&](const cv::Mat&, const Points& start, bool from_detection) {
    CHECK_FALSE(from_detection);
    starts.push_back(start);
    return ModelFit{start.array() + 1.0, starts.size() == 3 ? 100.0 : 0.5};  // the third fit: error above the limit (8)
  };
  std::vector<TrackResult> results;
  for (int i = 0; i < 6; ++i) {
    Frame frame;
    frame.index = i;
    frame.image = faces.images[0];
    results.push_back(tracking.Track(frame, fit));
  }
  REQUIRE(starts.size() == 3);  // frames 0, 2, 4
  CHECK(starts[0] == faces.shapes[0]);
  CHECK(results[0].success);
  CHECK(results[0].landmarks.points == (faces.shapes[0].array() + 1.0).matrix());
  CHECK(results[0].confidence == doctest::Approx(1.0));
  CHECK_FALSE(results[1].success);
  CHECK(results[1].message == "dlib start: no face detected");
  CHECK(results[2].success);
  CHECK_FALSE(results[4].success);
  CHECK(results[4].message == "the model did not fit from dlib's landmarks (error above the loss limit)");
  const nlohmann::json counts = tracking.RunCounts();
  CHECK(counts["starts_from_dlib"] == 3);
  CHECK(counts["dlib_failed"] == 3);
  CHECK(counts["fits_rejected"] == 1);
}

TEST_CASE("model tracking's saved state, restored into another, tracks on exactly; a start tracker that cannot save means none") {
  const Faces faces = PhantomTrainingFaces();
  const ModelTrackingOptions options = ModelTrackingOptions::For(Model(), FaceDetectorOptions(), 3, 1.0, 8.0);
  ModelTracking first(LandmarkScheme::IBug68(), options), second(LandmarkScheme::IBug68(), options);
  // A fit whose result depends on where it starts, so that the results carry the history.
  auto fit = [](const cv::Mat&, const Points& start, bool) {
    return ModelFit{(start.array() * 0.999 + 0.3).matrix(), 0.5};
  };
  auto frame = [&](int i) {
    Frame f;
    f.index = i;
    f.image = faces.images[0];
    f.starts_sequence = i == 0;
    return f;
  };
  for (int i = 0; i < 5; ++i) REQUIRE(first.Track(frame(i), fit).success);
  const std::optional<std::string> state = first.SaveState();
  REQUIRE(state.has_value());
  second.RestoreState(*state);
  CHECK(second.RunCounts() == first.RunCounts());
  for (int i = 5; i < 12; ++i) {
    const TrackResult a = first.Track(frame(i), fit), b = second.Track(frame(i), fit);
    REQUIRE(a.success);
    CHECK(b.success);
    CHECK(a.landmarks.points == b.landmarks.points);
    CHECK(a.confidence == b.confidence);
  }
  CHECK(second.RunCounts() == first.RunCounts());
  CHECK(first.RunCounts()["verifications"].get<int64_t>() >= 3);  // the confirmations' state went along
  CHECK_THROWS_AS(second.RestoreState(state->substr(0, 20)), Error);

  ModelTracking started(LandmarkScheme::IBug68(), options);
  started.StartFrom(std::make_unique<EvenFramesStart>(faces.shapes[0]), "dlib");
  CHECK_FALSE(started.SaveState().has_value());
}

TEST_CASE("model tracking saves its state before its first detection (no reference look yet), as a checkpoint may") {
  // A run's first checkpoint can come before any face was detected, or with --init dlib, where
  // the model tracker never detects: its confirmation has no reference patch then.
  const ModelTrackingOptions options = ModelTrackingOptions::For(Model(), FaceDetectorOptions(), 3, 1.0, 8.0);
  ModelTracking fresh(LandmarkScheme::IBug68(), options), restored(LandmarkScheme::IBug68(), options);
  const std::optional<std::string> state = fresh.SaveState();
  REQUIRE(state.has_value());
  restored.RestoreState(*state);
  CHECK(restored.SaveState() == state);
  CHECK(restored.RunCounts() == fresh.RunCounts());
}

}  // namespace hemiface
