#include "backends/common/shape_model.h"

#include <doctest/doctest.h>

#include <random>
#include <sstream>

#include "framework/util/errors.h"
#include "tests/support/test_support.h"

using namespace hemiface;

namespace {

// Faces made of the symmetric face plus two known deformations (mouth opening, brow raise)
// with random amplitudes, in random poses. Seeded.
std::vector<Points> SyntheticFaces(int count, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> amplitude(0.0, 1.0);
  std::uniform_real_distribution<double> angle(-0.4, 0.4), scale(0.5, 2.0), shift(-100, 100);
  const Points base = testing::SymmetricFace68();
  std::vector<Points> faces;
  for (int k = 0; k < count; ++k) {
    Points p = base;
    const double mouth = 4.0 * amplitude(random), brows = 2.0 * amplitude(random);
    for (int i : {56, 57, 58, 65, 66, 67}) p(i, 1) += mouth;
    for (int i = 17; i <= 26; ++i) p(i, 1) -= brows;
    faces.push_back(testing::SimilarityTransformed(p, angle(random), scale(random), shift(random), shift(random)));
  }
  return faces;
}

}  // namespace

TEST_CASE("generalised Procrustes: poses of one shape align onto one normalised mean") {
  const Points face = testing::RealFace68();
  std::vector<Points> shapes;
  for (int k = 0; k < 6; ++k) shapes.push_back(testing::SimilarityTransformed(face, 0.2 * k - 0.5, 0.5 + 0.3 * k, 10.0 * k, -5.0 * k));
  const GeneralisedProcrustesResult gpa = GeneralisedProcrustes(shapes);
  CHECK(gpa.converged);
  CHECK(RmsSize(gpa.mean) == doctest::Approx(1.0));
  CHECK(Centroid(gpa.mean).norm() < 1e-12);
  for (const Points& a : gpa.aligned) CHECK((a - gpa.mean).cwiseAbs().maxCoeff() < 1e-9);
  // Upright: turned to the shapes' average orientation. They are the face turned by -0.5 to
  // +0.5 rad in equal steps, so the mean is the face's own normalised copy, unturned.
  const Points upright = Centred(face) / RmsSize(face);
  CHECK((gpa.mean - upright).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("PCA finds the two deformations that made the faces, and rebuilds them") {
  const std::vector<Points> faces = SyntheticFaces(60, 11);
  ShapeModelOptions options;
  options.variance_kept = 0.999;
  options.limit_sd = 10;  // no clamping here: every training face must be rebuilt
  const ShapeModel model = ShapeModel::Train(faces, LandmarkScheme::IBug68(), options);
  CHECK(model.num_modes() == 2);
  CHECK(model.variance_kept() >= 0.999);
  CHECK(model.variances()(0) >= model.variances()(1));
  CHECK((model.modes().transpose() * model.modes() - Eigen::MatrixXd::Identity(2, 2)).cwiseAbs().maxCoeff() < 1e-9);
  // Every training face is within the model.
  for (const Points& f : faces) {
    const Points rebuilt = model.Constrain(f);
    CHECK((rebuilt - f).rowwise().norm().maxCoeff() < 1e-6 * RmsSize(f));
  }
}

TEST_CASE("parameters are clamped to +-3 SD; an implausible shape is pulled back") {
  const ShapeModel model = ShapeModel::Train(SyntheticFaces(60, 5), LandmarkScheme::IBug68());
  Eigen::VectorXd wild = Eigen::VectorXd::Constant(model.num_modes(), 100.0);
  const Eigen::VectorXd clamped = model.Clamp(wild);
  for (int m = 0; m < model.num_modes(); ++m) CHECK(clamped(m) == doctest::Approx(3.0 * std::sqrt(model.variances()(m))));
  Points face = testing::SymmetricFace68();
  face(30, 0) += 80;  // the nose tip far to one side: no mode makes that
  Eigen::VectorXd b;
  const Points constrained = model.Constrain(face, &b);
  CHECK(std::abs(constrained(30, 0) - testing::SymmetricFace68()(30, 0)) < 15);
  CHECK((model.Clamp(b) - b).norm() < 1e-12);
}

TEST_CASE("model file: write -> read round trip, and clear errors for bad files") {
  const ShapeModel model = ShapeModel::Train(SyntheticFaces(30, 3), LandmarkScheme::IBug68());
  std::stringstream file;
  model.Save(file);
  const std::string bytes = file.str();
  std::istringstream in(bytes);
  const ShapeModel loaded = ShapeModel::Load(in, "ibug68");
  CHECK(loaded.scheme_name() == "ibug68");
  CHECK(loaded.mean() == model.mean());
  CHECK(loaded.modes() == model.modes());
  CHECK(loaded.variances() == model.variances());
  CHECK(loaded.variance_kept() == model.variance_kept());
  CHECK(loaded.limit_sd() == model.limit_sd());

  auto error_of = [](const std::string& data, const std::string& scheme) {
    std::istringstream stream(data);
    try {
      ShapeModel::Load(stream, scheme);
    } catch (const Error& e) {
      CHECK(e.kind() == ErrorKind::kModel);
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(error_of(bytes, "other").find("is for scheme 'ibug68', not 'other'") != std::string::npos);
  CHECK(error_of("garbage that is not a model", "ibug68").find("bad magic") != std::string::npos);
  std::string wrong_version = bytes;
  wrong_version[4 + 20] = 7;  // the version follows the length-prefixed magic
  CHECK(error_of(wrong_version, "ibug68").find("format version 7") != std::string::npos);
  CHECK(error_of(bytes.substr(0, bytes.size() / 2), "ibug68").find("truncated") != std::string::npos);
}

TEST_CASE("bad training data: too few shapes, wrong point count, bad options") {
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  CHECK_THROWS_AS(ShapeModel::Train({testing::RealFace68()}, scheme), Error);
  CHECK_THROWS_AS(ShapeModel::Train({testing::RealFace68(), Points::Zero(5, 2)}, scheme), Error);
  ShapeModelOptions bad;
  bad.variance_kept = 1.5;
  std::string error;
  CHECK_FALSE(bad.Check(&error));
  CHECK(ShapeModelOptions().Check(&error));
}
