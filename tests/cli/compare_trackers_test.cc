// cli/compare_trackers.h: two trackers' tables compared frame by frame.

#include "cli/compare_trackers.h"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <vector>

namespace hemiface::cli {
namespace {

// A frames table of the iBUG 68 scheme: frame f is `shape` moved by offset(f) if tracked.
FramesTable Table(const std::vector<bool>& success, const Points& shape, double offset_per_frame, const std::vector<double>& m) {
  FramesTable t;
  t.num_points = 68;
  t.value_columns = {"m"};
  t.values.resize(1);
  for (size_t f = 0; f < success.size(); ++f) {
    t.frame.push_back(static_cast<int64_t>(f));
    t.success.push_back(success[f]);
    t.landmarks.push_back(success[f] ? Points(shape.array() + offset_per_frame * static_cast<double>(f)) : Points());
    t.values[0].push_back(success[f] ? m[f] : std::nan(""));
  }
  return t;
}

TEST_CASE("two trackers' tables: frame counts, landmark NME overall and per region, measure agreement") {
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  Points shape = scheme.reference_shape * 100.0;  // inter-ocular (36-45) distance 100 px
  REQUIRE((shape.row(36) - shape.row(45)).norm() == doctest::Approx(100.0));
  const FramesTable a = Table({true, true, false, true, false}, shape, 0.0, {1, 2, 0, 4, 0});
  // b: every point 3 px right of a's, in x only: NME 0.03 everywhere; m = a's + 1.
  FramesTable b = Table({true, false, true, true, false}, shape, 0.0, {2, 0, 3, 5, 0});
  for (Points& p : b.landmarks)
    if (p.rows()) p.col(0).array() += 3.0;
  const nlohmann::json c = CompareTrackers(a, b, scheme);
  CHECK(c["frames"]["both"] == 2);
  CHECK(c["frames"]["only_a"] == 1);
  CHECK(c["frames"]["only_b"] == 1);
  CHECK(c["frames"]["neither"] == 1);
  CHECK(c["landmarks"]["frames"] == 2);
  CHECK(c["landmarks"]["mean_nme"].get<double>() == doctest::Approx(0.03));
  CHECK(c["landmarks"]["regions"]["mouth"].get<double>() == doctest::Approx(0.03));
  const nlohmann::json m = c["measures"]["m"];
  CHECK(m["pairs"] == 2);  // frames 0 and 3
  CHECK(m["bland_altman"]["bias"].get<double>() == doctest::Approx(-1.0));
  CHECK(m["bland_altman"]["sd"].get<double>() == doctest::Approx(0.0));
  CHECK(m["pearson"].get<double>() == doctest::Approx(1.0));
  CHECK(m["icc_3_1"].get<double>() == doctest::Approx(1.0));
  CHECK(m["icc_2_1"].get<double>() < 1.0);  // the offset costs absolute agreement
}

}  // namespace
}  // namespace hemiface::cli
