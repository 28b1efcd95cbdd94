#include "measures/procrustes_asymmetry.h"

#include <doctest/doctest.h>

#include <cmath>

#include "framework/geometry/procrustes.h"
#include "framework/util/errors.h"
#include "tests/support/test_support.h"

using namespace hemiface;

namespace {

std::vector<double> Measure68(const Points& points, const ProcrustesAsymmetryOptions& options = {}) {
  auto measure = CreateProcrustesAsymmetry(options, LandmarkScheme::IBug68());
  TrackResult track;
  track.success = true;
  track.landmarks = Landmarks::AllVisible(points);
  const MeasureResult result = measure->Compute(Frame(), track);
  REQUIRE(result.valid);
  return result.values;
}

// The anatomical mirror image: flip x and swap every point with its partner, so the new
// subject's left is the old subject's right.
Points AnatomicalMirror(const Points& p) {
  const std::vector<int> partner = LandmarkScheme::IBug68().MirrorPartners();
  Points out(p.rows(), 2);
  for (int i = 0; i < p.rows(); ++i) out.row(i) << -p(partner[static_cast<size_t>(i)], 0), p(partner[static_cast<size_t>(i)], 1);
  return out;
}

}  // namespace

TEST_CASE("columns: px, normalised, one per region") {
  auto measure = CreateProcrustesAsymmetry({}, LandmarkScheme::IBug68());
  const std::vector<std::string> expected = {"procrustes_asym_px",    "procrustes_asym",      "procrustes_asym_brows",
                                             "procrustes_asym_eyes",  "procrustes_asym_jaw",  "procrustes_asym_mouth",
                                             "procrustes_asym_nose"};
  CHECK(measure->ColumnNames() == expected);
}

TEST_CASE("a mirror-symmetric face scores exactly zero") {
  const Points face = testing::SimilarityTransformed(testing::SymmetricFace68(), 0.3, 1.2, 200, 150);
  for (double v : Measure68(face)) CHECK(std::abs(v) < 1e-9);
}

TEST_CASE("rotation, scale, translation and flips of the whole face change nothing") {
  const Points face = testing::RealFace68();
  const std::vector<double> base = Measure68(face);
  CHECK(base[1] > 0.01);  // the real face is measurably asymmetric
  const std::vector<Points> variants = {testing::SimilarityTransformed(face, 0.5, 1.0, 0, 0), testing::SimilarityTransformed(face, 0.0, 1.0, -300, 77),
                                        testing::SimilarityTransformed(face, -1.1, 2.5, 40, -10), ReflectX(face), AnatomicalMirror(face)};
  const std::vector<double> scales = {1.0, 1.0, 2.5, 1.0, 1.0};
  for (size_t k = 0; k < variants.size(); ++k) {
    CAPTURE(k);
    const std::vector<double> v = Measure68(variants[k]);
    CHECK(std::abs(v[0] - scales[k] * base[0]) < 1e-9 * scales[k] * 100);
    for (size_t c = 1; c < v.size(); ++c) CHECK(std::abs(v[c] - base[c]) < 1e-9);
  }
}

TEST_CASE("displacing one mouth corner raises the score monotonically") {
  const Points symmetric = testing::SimilarityTransformed(testing::SymmetricFace68(), 0.0, 1.0, 250, 250);
  double previous_total = -1, previous_mouth = -1;
  for (double d = 0; d <= 12; d += 1.5) {
    Points face = symmetric;
    face(54, 0) += 0.6 * d;  // subject's left mouth corner pulled out and up
    face(54, 1) -= 0.8 * d;
    const std::vector<double> v = Measure68(face);
    CAPTURE(d);
    CHECK(v[1] > previous_total);
    CHECK(v[5] > previous_mouth);
    previous_total = v[1];
    previous_mouth = v[5];
  }
  CHECK(previous_total > 0.01);
}

TEST_CASE("hand-computed 4-point example") {
  // Points 0,1 on the subject's right (image left), 2,3 their partners on the left.
  // Right (-1,0),(-1,2) reflected -> (1,0),(1,2); left (1,0),(1,1). Both pairs lie on a
  // vertical line, so the best proper rotation is I and the translation (0,-0.5): residuals
  // 0.5 and 0.5, RMS 0.5 px. Inter-ocular distance |p0 - p2| = 2, normalised 0.25.
  LandmarkScheme scheme;
  scheme.name = "four";
  scheme.num_points = 4;
  scheme.pairs = {{2, 0}, {3, 1}};
  scheme.regions = {{"lower", {0, 2}}, {"upper", {1, 3}}};
  scheme.normalisation_a = 0;
  scheme.normalisation_b = 2;
  std::string error;
  REQUIRE(scheme.Check(&error));
  auto measure = CreateProcrustesAsymmetry({}, scheme);
  TrackResult track;
  track.success = true;
  Points p(4, 2);
  p << -1, 0, -1, 2, 1, 0, 1, 1;
  track.landmarks = Landmarks::AllVisible(p);
  const MeasureResult r = measure->Compute(Frame(), track);
  REQUIRE(r.valid);
  CHECK(measure->ColumnNames() == std::vector<std::string>{"procrustes_asym_px", "procrustes_asym",
                                                           "procrustes_asym_lower", "procrustes_asym_upper"});
  CHECK(r.values[0] == doctest::Approx(0.5).epsilon(1e-12));
  CHECK(r.values[1] == doctest::Approx(0.25).epsilon(1e-12));
  CHECK(r.values[2] == doctest::Approx(0.25).epsilon(1e-12));
  CHECK(r.values[3] == doctest::Approx(0.25).epsilon(1e-12));
}

TEST_CASE("a frame without landmarks gives no value") {
  auto measure = CreateProcrustesAsymmetry({}, LandmarkScheme::IBug68());
  const MeasureResult r = measure->Compute(Frame(), TrackResult());
  CHECK_FALSE(r.valid);
  CHECK(r.values.empty());
}

TEST_CASE("invisible points are left out, not filled") {
  Points face = testing::SymmetricFace68();
  face(54, 0) += 30;  // a wild point ...
  auto measure = CreateProcrustesAsymmetry({}, LandmarkScheme::IBug68());
  TrackResult track;
  track.success = true;
  track.landmarks = Landmarks::AllVisible(face);
  track.landmarks.visible[54] = false;  // ... that the tracker marked as not seen
  const MeasureResult r = measure->Compute(Frame(), track);
  REQUIRE(r.valid);
  CHECK(r.values[0] < 1e-9);
}

TEST_CASE("options: regions, points and weights choose what counts") {
  Points face = testing::SimilarityTransformed(testing::SymmetricFace68(), 0.0, 1.0, 250, 250);
  face(54, 1) -= 8;  // mouth asymmetry only
  ProcrustesAsymmetryOptions eyes_only;
  eyes_only.regions = {"eyes"};
  CHECK(Measure68(face, eyes_only)[0] < 1e-9);
  ProcrustesAsymmetryOptions mouth_only;
  mouth_only.regions = {"mouth"};
  CHECK(Measure68(face, mouth_only)[0] > 1.0);
  ProcrustesAsymmetryOptions mouth_ignored;
  mouth_ignored.region_weights = {{"mouth", 0.0}};
  CHECK(Measure68(face, mouth_ignored)[0] < 1e-9);
  ProcrustesAsymmetryOptions mouth_heavy;
  mouth_heavy.region_weights = {{"mouth", 5.0}};
  CHECK(Measure68(face, mouth_heavy)[0] > Measure68(face)[0]);
  ProcrustesAsymmetryOptions points;
  points.points = {36, 45, 39, 42};
  CHECK(Measure68(face, points)[0] < 1e-9);
}

TEST_CASE("bad options are usage errors naming the problem") {
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  ProcrustesAsymmetryOptions bad_region;
  bad_region.regions = {"mouht"};
  std::string error;
  CHECK_FALSE(bad_region.Check(scheme, &error));
  CHECK(error == "procrustes: unknown region 'mouht'; known: brows, eyes, jaw, mouth, nose");
  ProcrustesAsymmetryOptions bad_weight;
  bad_weight.region_weights = {{"mouth", -1}};
  CHECK_FALSE(bad_weight.Check(scheme, &error));
  ProcrustesAsymmetryOptions bad_point;
  bad_point.points = {70};
  CHECK_THROWS_AS(CreateProcrustesAsymmetry(bad_point, scheme), Error);
  ProcrustesAsymmetryOptions one_pair;
  one_pair.points = {36, 45};
  one_pair.include_midline = false;
  CHECK_THROWS_AS(CreateProcrustesAsymmetry(one_pair, scheme), Error);
  CHECK(ProcrustesAsymmetryOptions().Check(scheme, &error));
}
