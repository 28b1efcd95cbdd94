// The pose step through the command line: synthetic faces of the 3-D model at known poses,
// replayed as landmarks; the pose columns; the options and their bad values.

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <random>

#include "framework/geometry/landmark_scheme.h"
#include "framework/io/frames_table.h"
#include "framework/phantom/synthetic_face_3d.h"
#include "tests/support/test_support.h"

namespace hemiface {
namespace {

using testing::ExpectOneLineError;
using testing::RunHemiface;

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr int kUsage = 2, kData = 6;

struct SyntheticFrame {
  Landmarks landmarks;
  double yaw_deg = 0;
  bool smile = false;
};

// A landmarks-only frames.csv: 3 s of the face (identity weights N(0, identity_sd)) at poses
// within +-15 deg (the identity frames), then a symmetric face and a left smile at yaw -30..30
// in steps of 10, pitch 5, roll -5, `noise` px of noise; frame `collapsed_frame` (if >= 0)
// has all its points on one spot.
std::vector<SyntheticFrame> WriteSyntheticCsv(const std::string& path, int collapsed_frame, double identity_sd = 1.0,
                                              double noise = 0.3) {
  const FaceModel3d& model = BuiltinFaceModel3d();
  const Camera camera = Camera::ForImage(640, 480);
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0, identity_sd);
  SyntheticFace3d face;
  face.identity = Eigen::VectorXd(100);
  for (int k = 0; k < 100; ++k) face.identity(k) = normal(rng);
  face.offset_mm = SymmetrisingOffset(model, face.identity, LandmarkScheme::IBug68().MirrorPartners());
  face.position_mm = Eigen::Vector3d(30, -20, 650);
  std::vector<SyntheticFrame> frames;
  std::uniform_real_distribution<double> turn(-15, 15);
  for (int f = 0; f < 75; ++f) {
    face.euler = Eigen::Vector3d(0.3 * turn(rng), turn(rng), 0.3 * turn(rng)) * kDeg;
    frames.push_back({ProjectSyntheticFace3d(model, face, camera, noise, &rng), face.euler.y() / kDeg, false});
  }
  for (int smile = 0; smile < 2; ++smile) {
    face.expression = Eigen::VectorXd::Zero(model.expression.cols());
    if (smile) face.expression(model.ExpressionIndex("mouthSmile_L")) = 0.8;
    for (int yaw = -30; yaw <= 30; yaw += 10)
      for (int repeat = 0; repeat < 4; ++repeat) {
        face.euler = Eigen::Vector3d(5, yaw, -5) * kDeg;
        frames.push_back({ProjectSyntheticFace3d(model, face, camera, noise, &rng), static_cast<double>(yaw), smile == 1});
      }
  }
  if (collapsed_frame >= 0) frames[static_cast<size_t>(collapsed_frame)].landmarks.points.rowwise() = frames[0].landmarks.points.row(30);
  std::ofstream out(path);
  for (const std::string& name : FramesCsvHeader(68, {})) out << (name == "frame" ? "" : ",") << name;
  out << "\n";
  for (size_t f = 0; f < frames.size(); ++f) {
    char line[64];
    std::snprintf(line, sizeof(line), "%zu,%.6f,1,1", f, f / 25.0);
    out << line;
    for (int axis = 0; axis < 2; ++axis)
      for (int i = 0; i < 68; ++i) out << "," << frames[f].landmarks.points(i, axis);
    out << "\n";
  }
  return frames;
}

// The values of `column` in a frames.csv, by row.
const std::vector<double>& Column(const FramesTable& t, const std::string& column) {
  const auto it = std::find(t.value_columns.begin(), t.value_columns.end(), column);
  REQUIRE(it != t.value_columns.end());
  return t.values[static_cast<size_t>(it - t.value_columns.begin())];
}

// What a replayed synthetic video's frames.csv says, against its truth (frames 75 on, the
// frame `skip` left out): the yaw error, the symmetric face's corrected asymmetry at most, the
// image plane's at 30 deg, and how far the smile's corrected asymmetry strays from its mean at 0 deg.
struct ReplayResult {
  double yaw_mae = 0, worst_symmetric = 0, image_at_30 = 0, frontal_smile = 0, worst_smile = 0;
};

ReplayResult Evaluate(const FramesTable& t, const std::vector<SyntheticFrame>& truth, int skip) {
  const std::vector<double>&ry = Column(t, "pose_Ry"), &asym = Column(t, "procrustes_asym"),
                           &image = Column(t, "procrustes_asym_image");
  ReplayResult r;
  int n = 0;
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t f = 75; f < truth.size(); ++f) {
      if (static_cast<int>(f) == skip) continue;
      REQUIRE(std::isfinite(asym[f]));
      if (pass == 0) {
        r.yaw_mae += std::abs(ry[f] / kDeg - truth[f].yaw_deg);
        ++n;
        if (!truth[f].smile) r.worst_symmetric = std::max(r.worst_symmetric, asym[f]);
        if (!truth[f].smile && std::abs(truth[f].yaw_deg) == 30) r.image_at_30 = std::max(r.image_at_30, image[f]);
        if (truth[f].smile && truth[f].yaw_deg == 0) r.frontal_smile += asym[f] / 4;
      } else if (truth[f].smile) {
        r.worst_smile = std::max(r.worst_smile, std::abs(asym[f] / r.frontal_smile - 1));
      }
    }
  }
  r.yaw_mae /= n;
  MESSAGE("replayed synthetic faces: yaw MAE " << r.yaw_mae << " deg; symmetric face at most " << r.worst_symmetric
                                              << " (image plane at 30 deg: " << r.image_at_30 << "); left smile within "
                                              << 100 * r.worst_smile << "% of its frontal value " << r.frontal_smile);
  return r;
}

TEST_CASE("synthetic faces through the replay tracker: pose_Ry, and procrustes_asym seen from the front") {
  const std::string dir = testing::FreshDir("cli_pose_synthetic");
  const int collapsed = 80;
  const std::vector<SyntheticFrame> truth = WriteSyntheticCsv(dir + "/faces.csv", collapsed);
  const auto r = RunHemiface("measure '" + dir + "/faces.csv' --tracker replay --image-size 640x480 --write-3d --out '" + dir +
                             "/out' --quiet --no-report");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const FramesTable t = ReadFramesCsv(dir + "/out/frames.csv");
  CHECK(Column(t, "Z_67").size() == truth.size());  // --write-3d
  // The collapsed frame: landmarks, but no pose and no measure value.
  CHECK(Column(t, "pose_success")[collapsed] == 0);
  CHECK(std::isnan(Column(t, "pose_Ry")[collapsed]));
  CHECK(std::isnan(Column(t, "procrustes_asym")[collapsed]));
  const nlohmann::json summary = testing::ReadJsonFile(dir + "/out/summary.json");
  CHECK(summary["pose"]["run_counts"]["failed"] == 1);
  CHECK(summary["pose"]["run_counts"]["failure_reasons"].dump().find("collapsed landmarks") != std::string::npos);
  CHECK(summary["pose"]["identity"]["frames_used"].get<int>() >= 29);
  const ReplayResult e = Evaluate(t, truth, collapsed);
  CHECK(e.yaw_mae <= 2.0);
  CHECK(e.image_at_30 > 0.15);
  CHECK(e.worst_symmetric <= 0.03);
  CHECK(e.worst_smile <= 0.25);
}

// Issue 15's synthetic bars through the replay tracker, for a face at 1.5 SD without noise,
// with --pose-landmarks exact (the options for landmarks that follow the 3-D model): the
// symmetric face at most 0.01 and the smile within 10% over |yaw| <= 30. Measured 2026-12-18:
// exact 0.0033 and 1.4%, the defaults 0.0065 and 3.4% (on this face; over 40 people they
// miss for three, framework/pose/head_pose_test).
TEST_CASE("a face far from the mean through the replay tracker: --pose-landmarks exact") {
  const std::string dir = testing::FreshDir("cli_pose_exact");
  const std::vector<SyntheticFrame> truth = WriteSyntheticCsv(dir + "/faces.csv", -1, 1.5, 0.0);
  ReplayResult e[2];
  for (int exact = 0; exact < 2; ++exact) {
    const std::string out = dir + (exact ? "/exact" : "/default");
    const auto r = RunHemiface("measure '" + dir + "/faces.csv' --tracker replay --image-size 640x480 --out '" + out +
                               "' --quiet --no-report" + (exact ? " --pose-landmarks exact" : ""));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const nlohmann::json fit = testing::ReadJsonFile(out + "/summary.json")["pose"]["fit"];
    CHECK(fit["symmetric_identity"] == (exact == 1));
    CHECK(fit["identity_prior_per_frame"].get<double>() == (exact ? 0.3 : 10.0));
    e[exact] = Evaluate(ReadFramesCsv(out + "/frames.csv"), truth, -1);
  }
  CHECK(e[1].yaw_mae <= 2.0);
  CHECK(e[1].worst_symmetric <= 0.01);
  CHECK(e[1].worst_smile <= 0.10);
}

// `csv` (a frames.csv with pose columns) copied to `path` with `edit` applied to each data
// row's pose_Ry field (its index in the header found by name).
void CopyEditingPoseRy(const std::string& csv, const std::string& path, const std::function<std::string(size_t, const std::string&)>& edit) {
  std::ifstream in(csv);
  std::ofstream out(path);
  std::string line;
  size_t column = 0, row = 0;
  for (bool header = true; std::getline(in, line); header = false) {
    std::vector<std::string> fields;
    std::stringstream split(line);
    for (std::string field; std::getline(split, field, ',');) fields.push_back(field);
    if (!line.empty() && line.back() == ',') fields.push_back("");
    if (header) {
      column = static_cast<size_t>(std::find(fields.begin(), fields.end(), "pose_Ry") - fields.begin());
      REQUIRE(column < fields.size());
    } else {
      fields[column] = edit(row++, fields[column]);
    }
    for (size_t k = 0; k < fields.size(); ++k) out << (k ? "," : "") << fields[k];
    out << "\n";
  }
}

TEST_CASE("a replayed file's pose columns: compared with the fit, never used for it; bad values refused") {
  const std::string dir = testing::FreshDir("cli_pose_reported");
  WriteSyntheticCsv(dir + "/faces.csv", 80);
  const std::string options = " --tracker replay --image-size 640x480 --quiet --no-report -m procrustes";
  auto run = [&](const std::string& csv, const std::string& out) {
    const auto r = RunHemiface("measure '" + csv + "'" + options + " --out '" + dir + "/" + out + "'");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    return testing::ReadJsonFile(dir + "/" + out + "/summary.json");
  };
  CHECK_FALSE(run(dir + "/faces.csv", "first")["pose"]["run_counts"].contains("reported_pose"));
  // hemiface's own frames.csv replayed: the same landmarks give the same fit.
  const nlohmann::json same = run(dir + "/first/frames.csv", "same")["pose"]["run_counts"]["reported_pose"];
  INFO(same.dump());
  CHECK(same["frames"] == 130);  // 131 frames, the collapsed one without a pose
  for (const char* angle : {"pose_Rx", "pose_Ry", "pose_Rz"}) {
    CHECK(same[angle]["mean_abs_difference_deg"].get<double>() < 1e-3);
    CHECK(same[angle]["pearson"].get<double>() > 0.9999);
  }
  // A file whose yaw is 5 degrees off (another tool's): the fit is hemiface's own, and the
  // difference is reported.
  CopyEditingPoseRy(dir + "/first/frames.csv", dir + "/shifted.csv", [](size_t, const std::string& value) {
    return value.empty() ? value : std::to_string(std::stod(value) + 5 * kDeg);
  });
  const nlohmann::json shifted = run(dir + "/shifted.csv", "shifted");
  CHECK(shifted["pose"]["run_counts"]["reported_pose"]["pose_Ry"]["mean_abs_difference_deg"].get<double>() ==
        doctest::Approx(5).epsilon(0.001));
  CHECK(shifted["pose"]["run_counts"]["reported_pose"]["pose_Rx"]["mean_abs_difference_deg"].get<double>() < 1e-3);
  const FramesTable a = ReadFramesCsv(dir + "/same/frames.csv"), b = ReadFramesCsv(dir + "/shifted/frames.csv");
  REQUIRE(a.values.size() == b.values.size());
  size_t differing = 0;
  for (size_t c = 0; c < a.values.size(); ++c)
    for (size_t f = 0; f < a.values[c].size(); ++f)
      differing += a.values[c][f] == b.values[c][f] || (std::isnan(a.values[c][f]) && std::isnan(b.values[c][f])) ? 0 : 1;
  CHECK(differing == 0);
  // A pose value that is not a number: the file is refused, naming the line.
  CopyEditingPoseRy(dir + "/first/frames.csv", dir + "/bad.csv",
                    [](size_t row, const std::string& value) { return row == 3 ? std::string("abc") : value; });
  ExpectOneLineError("measure '" + dir + "/bad.csv'" + options + " --out '" + dir + "/bad'", kData,
                     "bad.csv' line 5: pose_Ry is not a finite number");
}

TEST_CASE("the tracker bias: the pretrained dlib model's for its landmarks, replayed or not; none for others") {
  const std::string dir = testing::FreshDir("cli_pose_bias");
  auto bias_of = [&](const std::string& out) {
    const nlohmann::json tracker_bias = testing::ReadJsonFile(dir + "/" + out + "/summary.json")["pose"]["tracker_bias"];
    return tracker_bias.is_object() ? tracker_bias["name"].get<std::string>() : tracker_bias.get<std::string>();
  };
  auto run = [&](const std::string& args, const std::string& out) {
    const auto r = RunHemiface(args + " --out '" + dir + "/" + out + "' --quiet --no-report");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
  };
  run("measure '" + testing::DemoVideo() + "'", "dlib");
  CHECK(bias_of("dlib") == "dlib68");
  // hemiface's own frames.csv replayed: its summary.json says which model placed the landmarks.
  const std::string replayed = "measure '" + dir + "/dlib/frames.csv' --tracker replay";
  run(replayed, "replayed");
  CHECK(bias_of("replayed") == "dlib68");
  run(replayed + " --tracker-bias none", "replayed_none");
  CHECK(bias_of("replayed_none") == "none");
  const FramesTable a = ReadFramesCsv(dir + "/dlib/frames.csv"), b = ReadFramesCsv(dir + "/replayed/frames.csv"),
                    c = ReadFramesCsv(dir + "/replayed_none/frames.csv");
  const std::vector<double> asym_a = Column(a, "procrustes_asym"), asym_b = Column(b, "procrustes_asym"),
                            asym_c = Column(c, "procrustes_asym");
  REQUIRE(asym_a.size() == asym_c.size());
  double largest_ab = 0, largest_ac = 0;
  for (size_t k = 0; k < asym_a.size(); ++k) {
    if (std::isnan(asym_a[k])) continue;
    largest_ab = std::max(largest_ab, std::abs(asym_a[k] - asym_b[k]));
    largest_ac = std::max(largest_ac, std::abs(asym_a[k] - asym_c[k]));
  }
  CHECK(largest_ab < 1e-5);   // the same landmarks, the same table: the same values
  CHECK(largest_ac > 1e-4);   // the table changes them (the demo pans; its head does not turn much)
  CHECK(Column(b, "pose_Ry") == Column(c, "pose_Ry"));  // the table changes the frontal view, not the fit
  // Landmarks from elsewhere: no table, unless asked for.
  const std::string csv = dir + "/faces.csv";
  WriteSyntheticCsv(csv, 80);
  run("measure '" + csv + "' --tracker replay --image-size 640x480", "synthetic");
  CHECK(bias_of("synthetic") == "none");
  run("measure '" + csv + "' --tracker replay --image-size 640x480 --tracker-bias dlib68", "synthetic_dlib68");
  CHECK(bias_of("synthetic_dlib68") == "dlib68");
  const std::string out = " --out '" + dir + "/o'";
  ExpectOneLineError("measure '" + csv + "' --tracker replay --image-size 640x480 --tracker-bias openface" + out, kUsage,
                     "--tracker-bias: expected auto, none or dlib68, got 'openface'");
  ExpectOneLineError("measure '" + csv + "' --tracker replay --pose-correction none --tracker-bias none" + out, kUsage,
                     "--tracker-bias applies to the pose step, which --pose-correction none turns off");
  ExpectOneLineError("measure '" + csv + "' --tracker replay --image-size 640x480 --turn-calibration inner" + out, kUsage,
                     "--turn-calibration: expected all, jaw or none, got 'inner'");
  ExpectOneLineError("measure '" + csv + "' --tracker replay --pose-correction none --turn-calibration jaw" + out, kUsage,
                     "--turn-calibration applies to the pose step, which --pose-correction none turns off");
  ExpectOneLineError("measure '" + csv + "' --tracker replay --image-size 640x480 --pose-landmarks model" + out, kUsage,
                     "--pose-landmarks: expected tracker or exact, got 'model'");
  ExpectOneLineError("measure '" + csv + "' --tracker replay --pose-correction none --pose-landmarks exact" + out, kUsage,
                     "--pose-landmarks applies to the pose step, which --pose-correction none turns off");
}

TEST_CASE("pose options: bad values, options of a step that is off, a scheme without a 3-D model") {
  const std::string dir = testing::FreshDir("cli_pose_bad");
  const std::string demo = "'" + testing::DemoVideo() + "'";
  const std::string out = " --out '" + dir + "/o'";
  ExpectOneLineError("measure " + demo + " --pose-correction sideways" + out, kUsage, "--pose-correction: expected frontal or none");
  ExpectOneLineError("measure " + demo + " --max-yaw 0" + out, kUsage, "--max-yaw must be in (0, 90] degrees");
  ExpectOneLineError("measure " + demo + " --focal-length -5" + out, kUsage, "--focal-length must be > 0 pixels");
  ExpectOneLineError("measure " + demo + " --pose-correction none --max-yaw 20" + out, kUsage,
                     "--max-yaw applies to the pose step, which --pose-correction none turns off");
  ExpectOneLineError("measure " + demo + " --pose-correction none --write-3d" + out, kUsage, "--write-3d applies to the pose step");
  ExpectOneLineError("measure " + demo + " -m texture --pose-correction none --texture-max-angle 50" + out, kUsage,
                     "--texture-max-angle applies to the pose step");
  ExpectOneLineError("measure " + demo + " -m texture --texture-max-angle 95" + out, kUsage,
                     "texture: the surface angle limit must be in (0, 90] degrees");
  ExpectOneLineError("measure " + demo + " --texture-max-angle 50" + out, kUsage, "texture");
  ExpectOneLineError("measure " + demo + " --image-size 640x480" + out, kUsage, "--image-size is for inputs without images");
  // Landmarks without images and without a size to place them in.
  const std::string csv = dir + "/faces.csv";
  WriteSyntheticCsv(csv, 80);
  ExpectOneLineError("measure '" + csv + "' --tracker replay" + out, kUsage, "give --image-size WIDTHxHEIGHT, or --pose-correction none");
  ExpectOneLineError("measure '" + csv + "' --tracker replay --image-size 640by480" + out, kUsage, "--image-size: expected WIDTHxHEIGHT");
  // A custom scheme has no 3-D model: one line, and --pose-correction none still works.
  LandmarkScheme scheme = LandmarkScheme::IBug68();
  scheme.name = "my68";
  SaveLandmarkScheme(scheme, dir + "/my68.json");
  const std::string custom = "measure '" + csv + "' --tracker replay --scheme '" + dir + "/my68.json'";
  ExpectOneLineError(custom + " --image-size 640x480" + out, kUsage,
                     "landmark scheme 'my68' has no 3-D face model for the pose step; give --pose-correction none");
  const auto r = RunHemiface(custom + " --pose-correction none" + out + " --quiet --no-report");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  const FramesTable t = ReadFramesCsv(dir + "/o/frames.csv");
  CHECK(std::find(t.value_columns.begin(), t.value_columns.end(), "pose_Ry") == t.value_columns.end());
  CHECK(std::find(t.value_columns.begin(), t.value_columns.end(), "procrustes_asym_image") == t.value_columns.end());
}

}  // namespace
}  // namespace hemiface
