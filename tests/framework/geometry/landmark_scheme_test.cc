#include "framework/geometry/landmark_scheme.h"

#include <doctest/doctest.h>

#include <fstream>
#include <set>

#include "framework/util/errors.h"
#include "tests/support/test_support.h"

using namespace hemiface;

TEST_CASE("iBUG 68: 29 mirror pairs, 10 midline points, every point used once") {
  const LandmarkScheme s = LandmarkScheme::IBug68();
  std::string error;
  CHECK(s.Check(&error));
  CHECK(s.num_points == 68);
  CHECK(s.pairs.size() == 29);
  CHECK(s.midline.size() == 10);
  std::set<int> used(s.midline.begin(), s.midline.end());
  for (const MirrorPair& p : s.pairs) {
    used.insert(p.left);
    used.insert(p.right);
  }
  CHECK(used.size() == 68);
  for (int m : s.midline) CHECK(s.MirrorPartners()[static_cast<size_t>(m)] == m);
}

TEST_CASE("iBUG 68: left and right are the subject's; 36-41 is the subject's right eye") {
  const LandmarkScheme s = LandmarkScheme::IBug68();
  // In an unmirrored photo the subject's right side is on the image's left (smaller x).
  const Points face = testing::RealFace68();
  for (const MirrorPair& p : s.pairs) {
    CAPTURE(p.left);
    CHECK(face(p.left, 0) > face(p.right, 0));
  }
  for (int i = 36; i <= 41; ++i) {
    bool is_right = false;
    for (const MirrorPair& p : s.pairs) is_right |= p.right == i;
    CHECK(is_right);
  }
  CHECK(s.normalisation_a == 36);
  CHECK(s.normalisation_b == 45);
}

TEST_CASE("scheme file: write -> read round trip") {
  const std::string dir = testing::FreshDir("scheme_round_trip");
  const LandmarkScheme s = LandmarkScheme::IBug68();
  SaveLandmarkScheme(s, dir + "/ibug.json");
  const LandmarkScheme r = LoadLandmarkScheme(dir + "/ibug.json");
  CHECK(r.name == s.name);
  CHECK(r.num_points == s.num_points);
  REQUIRE(r.pairs.size() == s.pairs.size());
  for (size_t i = 0; i < s.pairs.size(); ++i) {
    CHECK(r.pairs[i].left == s.pairs[i].left);
    CHECK(r.pairs[i].right == s.pairs[i].right);
  }
  CHECK(r.midline == s.midline);
  CHECK(r.regions == s.regions);
  CHECK(r.normalisation_a == s.normalisation_a);
  CHECK(r.normalisation_b == s.normalisation_b);
  CHECK((r.reference_shape - s.reference_shape).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(ResolveLandmarkScheme("ibug68").num_points == 68);
}

TEST_CASE("scheme file: bad files are data errors with a clear message") {
  const std::string dir = testing::FreshDir("scheme_bad");
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  auto message = [](const std::string& path) {
    try {
      LoadLandmarkScheme(path);
    } catch (const Error& e) {
      CHECK(e.kind() == ErrorKind::kData);
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(message(write("v2.json", R"({"format":"hemiface-scheme","version":2})")).find("has version 2") != std::string::npos);
  CHECK(message(write("nomagic.json", R"({"version":1})")).find("lacks \"format\"") != std::string::npos);
  CHECK(message(write("junk.json", "not json")).find("not valid JSON") != std::string::npos);
  CHECK(message(write("range.json", R"({"format":"hemiface-scheme","version":1,"name":"x","num_points":3,
      "pairs":[[0,5]],"normalisation":[0,1]})")).find("out of range") != std::string::npos);
  CHECK(message(write("twice.json", R"({"format":"hemiface-scheme","version":1,"name":"x","num_points":3,
      "pairs":[[0,1]],"midline":[1],"normalisation":[0,1]})")).find("more than one") != std::string::npos);
  // A corrupt count is refused before the 8 GB of its point table (found by fuzz/scheme_fuzz).
  CHECK(message(write("huge.json", R"({"format":"hemiface-scheme","version":1,"name":"x","num_points":2147483647,
      "pairs":[[0,1]],"normalisation":[0,1]})")).find("num_points must be in [1, 100000], got 2147483647") != std::string::npos);
  try {
    LoadLandmarkScheme(dir + "/absent.json");
    CHECK(false);
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kInput);
  }
}

TEST_CASE("iBUG 68 reference shape: mirror-symmetric, unit inter-ocular distance, upright") {
  const LandmarkScheme s = LandmarkScheme::IBug68();
  const Points& r = s.reference_shape;
  REQUIRE(r.rows() == 68);
  for (const MirrorPair& p : s.pairs) {
    CHECK(r(p.left, 0) == doctest::Approx(-r(p.right, 0)));
    CHECK(r(p.left, 1) == doctest::Approx(r(p.right, 1)));
    CHECK(r(p.left, 0) > 0);  // subject's left on +x, as in an unmirrored image
  }
  for (int m : s.midline) CHECK(r(m, 0) == 0.0);
  CHECK((r.row(45) - r.row(36)).norm() == doctest::Approx(1.0).epsilon(1e-3));
  CHECK(r(8, 1) > r(27, 1));  // chin below the nose bridge (y down)
}
