// Integration: the hemiface binary on the demo video generated from the real photo.

#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "framework/util/csv.h"
#include "framework/util/file_hash.h"
#include "tests/support/test_support.h"

using namespace hemiface;
using hemiface::testing::RunHemiface;

namespace {

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int Column(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    FAIL("no column " << name);
    return -1;
  }
  double Value(size_t row, const std::string& name) const {
    double v = NAN;
    REQUIRE(ParseFiniteDouble(rows[row][static_cast<size_t>(Column(name))], &v));
    return v;
  }
};

Table ReadTable(const std::string& path) {
  CsvReader reader(path);
  Table t;
  t.header = reader.header();
  std::vector<std::string> f;
  while (reader.Next(&f)) t.rows.push_back(f);
  return t;
}

nlohmann::json ReadJson(const std::string& path) { return hemiface::testing::ReadJsonFile(path); }

// One dlib run over the demo video shared by the test cases below.
const std::string& DemoRun() {
  static const std::string out = [] {
    const std::string dir = testing::FreshDir("cli_demo");
    const auto r = RunHemiface("measure '" + testing::DemoVideo() + "' --out '" + dir + "' --quiet");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    return dir;
  }();
  return out;
}

}  // namespace

TEST_CASE("list prints every tracker and measure with a description") {
  const auto r = RunHemiface("list");
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("  dlib ") != std::string::npos);
  CHECK(r.output.find("  replay ") != std::string::npos);
  CHECK(r.output.find("  procrustes ") != std::string::npos);
  CHECK(RunHemiface("measure --help").output.find("--procrustes-weight") != std::string::npos);
  CHECK(RunHemiface("list --help").exit_code == 0);
  CHECK(RunHemiface("--help").exit_code == 0);
}

TEST_CASE("demo video through dlib: every frame tracked, landmarks on the face, asymmetry stable") {
  const Table t = ReadTable(DemoRun() + "/frames.csv");
  REQUIRE(t.rows.size() == 250);
  // frame, timestamp, success, confidence, landmarks, the pose step's 8 columns, procrustes'
  // 7 (pose-corrected) and procrustes_asym_image.
  CHECK(t.header.size() == 4 + 136 + 8 + 7 + 1);
  CHECK(t.header[4] == "x_0");
  CHECK(t.header[4 + 68] == "y_0");
  CHECK(t.header[4 + 136] == "pose_success");
  CHECK(t.header[4 + 136 + 5] == "pose_Ry");
  CHECK(t.header.back() == "procrustes_asym_image");
  std::vector<double> asym;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    CAPTURE(i);
    CHECK(t.Value(i, "frame") == static_cast<double>(i));
    CHECK(t.Value(i, "timestamp") == doctest::Approx(i / 25.0));
    CHECK(t.Value(i, "success") == 1);
    double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
    for (int p = 0; p < 68; ++p) {
      const double x = t.Value(i, "x_" + std::to_string(p)), y = t.Value(i, "y_" + std::to_string(p));
      min_x = std::min(min_x, x), max_x = std::max(max_x, x), min_y = std::min(min_y, y), max_y = std::max(max_y, y);
    }
    // The face stays in the 640x360 frame; its landmark box is 140-260 px wide as it zooms.
    CHECK(min_x > 0);
    CHECK(max_x < 640);
    CHECK(min_y > 0);
    CHECK(max_y < 360);
    CHECK(max_x - min_x > 140);
    CHECK(max_x - min_x < 260);
    asym.push_back(t.Value(i, "procrustes_asym"));
  }
  // Pure head motion, same expression: the normalised asymmetry stays small and steady.
  double mean = 0;
  for (double a : asym) mean += a / static_cast<double>(asym.size());
  double ss = 0;
  for (double a : asym) ss += (a - mean) * (a - mean);
  const double sd = std::sqrt(ss / static_cast<double>(asym.size() - 1));
  MESSAGE("demo asymmetry mean " << mean << " sd " << sd);
  CHECK(mean > 0.005);
  CHECK(mean < 0.05);
  CHECK(sd < 0.5 * mean);
  CHECK(*std::max_element(asym.begin(), asym.end()) < 0.08);
}

TEST_CASE("summary.json records input hash, tracker, options with defaults, counts and statistics") {
  const nlohmann::json s = ReadJson(DemoRun() + "/summary.json");
  CHECK(s["status"] == "complete");
  CHECK(s["input"]["sha256"] == Sha256OfFile(testing::DemoVideo()));
  CHECK(s["tracker"]["name"] == "dlib");
  CHECK(s["tracker"]["settings"]["model_sha256"].get<std::string>().size() == 64);
  CHECK(s["options"]["verify-interval"] == 10);
  CHECK(s["options"]["tracker"] == "dlib");
  CHECK(s["frames"]["total"] == 250);
  CHECK(s["frames"]["success"] == 250);
  CHECK(s["frames"]["failed"] == 0);
  for (const char* key : {"mean", "median", "p95", "max", "frame_of_max"}) CHECK(s["statistics"]["procrustes_asym"].contains(key));
  CHECK(s["statistics"]["procrustes_asym"]["count"] == 250);
  CHECK(s["fps"].get<double>() > 0);
  CHECK(s["versions"].contains("opencv"));
  CHECK(s["measures"][0]["name"] == "procrustes");
}

// frames.csv keeps landmarks to 1e-4 px, so replayed values agree to that precision.
TEST_CASE("replay round trip: measuring our own frames.csv gives the same values") {
  const Table original = ReadTable(DemoRun() + "/frames.csv");
  const std::string with_video = testing::FreshDir("cli_replay_video");
  auto r = RunHemiface("measure '" + testing::DemoVideo() + "' --tracker replay --landmarks '" + DemoRun() +
                       "/frames.csv' --out '" + with_video + "' --quiet");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string landmarks_only = testing::FreshDir("cli_replay_only");
  r = RunHemiface("measure '" + DemoRun() + "/frames.csv' --tracker replay --out '" + landmarks_only + "' --quiet");
  REQUIRE(r.exit_code == 0);
  for (const std::string& dir : {with_video, landmarks_only}) {
    const Table replayed = ReadTable(dir + "/frames.csv");
    REQUIRE(replayed.rows.size() == original.rows.size());
    CHECK(replayed.header == original.header);
    for (size_t i = 0; i < original.rows.size(); ++i) {
      for (const char* c : {"procrustes_asym_px", "procrustes_asym", "procrustes_asym_mouth", "x_48", "timestamp"})
        CHECK(replayed.Value(i, c) == doctest::Approx(original.Value(i, c)).epsilon(1e-4));
    }
  }
  CHECK(ReadJson(landmarks_only + "/summary.json")["input"]["kind"] == "landmarks");
}

TEST_CASE("an image folder of stills: each photo detected afresh") {
  const std::string dir = testing::FreshDir("cli_stills");
  std::filesystem::create_directories(dir + "/photos");
  std::filesystem::copy_file(testing::GraceHopperPhoto(), dir + "/photos/one.jpg");
  std::filesystem::copy_file(testing::GraceHopperPhoto(), dir + "/photos/two.jpg");
  const auto r = RunHemiface("measure '" + dir + "/photos' --stills --out '" + dir + "/out' --quiet");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const Table t = ReadTable(dir + "/out/frames.csv");
  REQUIRE(t.rows.size() == 2);
  // Independent detections of the same photo give the same landmarks.
  CHECK(t.Value(0, "procrustes_asym") == t.Value(1, "procrustes_asym"));
  CHECK(ReadJson(dir + "/out/summary.json")["input"]["kind"] == "stills");
}

TEST_CASE("the model cache: the first run fills it, later runs map it, with the same landmarks") {
  const std::string dir = testing::FreshDir("cli_model_cache");
  std::filesystem::create_directories(dir + "/photos");
  std::filesystem::copy_file(testing::GraceHopperPhoto(), dir + "/photos/one.jpg");
  auto run = [&](const std::string& name, const std::string& cache) {
    const auto r = RunHemiface("measure '" + dir + "/photos' --stills --out '" + dir + "/" + name + "' --quiet --no-report",
                               "HEMIFACE_CACHE_DIR='" + cache + "'");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    return testing::ReadTextFile(dir + "/" + name + "/frames.csv");
  };
  const std::string uncached = run("off", "off");
  const std::string cache = dir + "/cache";
  const std::string filled = run("first", cache);
  const std::string sha = Sha256OfFile("/usr/share/dlib/shape_predictor_68_face_landmarks.dat");
  CHECK(std::filesystem::exists(cache + "/dlib-predictor/" + sha + ".flat"));
  CHECK(!std::filesystem::is_empty(cache + "/dlib-detector"));
  CHECK(!std::filesystem::is_empty(cache + "/file-sha256"));
  const std::string mapped = run("second", cache);
  CHECK(filled == uncached);
  CHECK(mapped == uncached);
  // A damaged flat file is parsed anew and replaced.
  std::filesystem::resize_file(cache + "/dlib-predictor/" + sha + ".flat", 1000);
  CHECK(run("damaged", cache) == uncached);
  CHECK(std::filesystem::file_size(cache + "/dlib-predictor/" + sha + ".flat") > 1000);
}

TEST_CASE("procrustes options reach the measure") {
  const std::string dir = testing::FreshDir("cli_options");
  // procrustes named twice is measured once.
  const auto r = RunHemiface("measure '" + DemoRun() + "/frames.csv' --tracker replay -m procrustes -m procrustes --procrustes-regions eyes,mouth "
                             "--procrustes-weight mouth=2 --out '" + dir + "' --quiet");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const Table t = ReadTable(dir + "/frames.csv");
  // The pose step's 8 columns, then procrustes: px, normalised, eyes, mouth, image plane.
  CHECK(t.header.back() == "procrustes_asym_image");
  CHECK(t.header[t.header.size() - 2] == "procrustes_asym_mouth");
  CHECK(t.header.size() == 4 + 136 + 8 + 5);
  const nlohmann::json s = ReadJson(dir + "/summary.json");
  CHECK(s["measures"][0]["settings"]["region_weights"]["mouth"] == 2.0);
}

TEST_CASE("--measure all: every measure's columns, relations in summary.json, neutral recorded") {
  const std::string dir = testing::FreshDir("cli_all");
  const auto r = RunHemiface("measure '" + testing::DemoVideo() + "' --measure all --movement-scale --out '" + dir + "' --quiet");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const Table t = ReadTable(dir + "/frames.csv");
  REQUIRE(t.rows.size() == 250);
  CHECK(t.Column("movement_laterality") > 0);
  CHECK(t.Column("texture_asym_mean") > 0);
  CHECK(t.Column("procrustes_asym") > 0);
  const nlohmann::json s = ReadJson(dir + "/summary.json");
  for (const char* relation : {"share_left_moves_more", "pearson_left_right_movement", "pearson_asymmetry_movement",
                               "pearson_shape_texture"}) {
    CAPTURE(relation);
    REQUIRE(s["relations"].contains(relation));
    CHECK(s["relations"][relation]["frames"] == 250);
    CHECK(s["relations"][relation]["frames_excluded"] == 0);
  }
  const auto& movement = s["measures"][0];
  REQUIRE(movement["name"] == "movement");
  const int neutral = movement["settings"]["neutral"]["frame"].get<int>();
  CHECK(neutral >= 0);
  CHECK(neutral < 75);  // within the first 3 s at 25 fps
  // Pure head motion with scale allowed: the halves hardly move; the neutral frame itself not at all.
  CHECK(s["statistics"]["movement"]["median"].get<double>() < 0.03);
  CHECK(t.Value(static_cast<size_t>(neutral), "movement_px") < 1e-6);
  // The same face throughout: texture asymmetry stays in a narrow band.
  CHECK(s["statistics"]["texture_asym_mean"]["p95"].get<double>() < 1.5 * s["statistics"]["texture_asym_mean"]["median"].get<double>());
}

TEST_CASE("the neutral face by frame, by time and from a .pts file") {
  const std::string dir = testing::FreshDir("cli_neutral");
  auto run = [&](const std::string& option, const std::string& name) {
    const auto r = RunHemiface("measure '" + DemoRun() + "/frames.csv' --tracker replay --measure movement " + option +
                               " --out '" + dir + "/" + name + "' --quiet");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    return ReadTable(dir + "/" + name + "/frames.csv");
  };
  const Table by_frame = run("--neutral-frame 40", "frame");
  CHECK(by_frame.Value(40, "movement_px") < 1e-9);
  CHECK(by_frame.Value(41, "movement_px") > 0);
  const Table by_time = run("--neutral-time 1.6", "time");  // 1.6 s x 25 fps = frame 40
  CHECK(by_time.Value(40, "movement_px") < 1e-9);
  // Frame 40's landmarks as a .pts file (WritePts writes 1-based, ReadPts reads them back).
  const Table demo = ReadTable(DemoRun() + "/frames.csv");
  std::ofstream pts(dir + "/neutral.pts");
  pts << "version: 1\nn_points: 68\n{\n";
  for (int i = 0; i < 68; ++i)
    pts << demo.rows[40][static_cast<size_t>(demo.Column("x_" + std::to_string(i)))] << " "
        << demo.rows[40][static_cast<size_t>(demo.Column("y_" + std::to_string(i)))] << "\n";
  pts << "}\n";
  pts.close();
  const Table by_file = run("--neutral-landmarks '" + dir + "/neutral.pts'", "file");
  // The file is 1-based: every point is 1 px off frame 40 along both axes, a pure translation.
  // Movement is measured in the head's frame: the file's face is fitted on its own, frame 40
  // from frame 39's fit, and 1 px moves the face's camera ray a little; the two agree to
  // within the fit's tolerance.
  CHECK(by_file.Value(40, "movement_px") < 0.05);
}
