// Integration: `hemiface phantom` makes a video with known, injected asymmetry from the real
// photo, and `hemiface measure` is validated against it (ground truth replayed, then dlib).

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "framework/io/pts_io.h"
#include "framework/phantom/phantom_2d.h"
#include "framework/stats/descriptive.h"
#include "framework/util/csv.h"
#include "framework/util/file_hash.h"
#include "tests/support/test_support.h"

using namespace hemiface;
using hemiface::testing::RunHemiface;

namespace {

constexpr int kUsage = 2, kInput = 3, kOutput = 5, kData = 6;
constexpr int kFrames = 350;  // the default script: 14 s at 25 fps

nlohmann::json ReadJson(const std::string& path) { return hemiface::testing::ReadJsonFile(path); }

Points PointsFromJson(const nlohmann::json& j) {
  Points p(static_cast<Eigen::Index>(j.size()), 2);
  for (size_t i = 0; i < j.size(); ++i) p.row(static_cast<Eigen::Index>(i)) << j[i][0].get<double>(), j[i][1].get<double>();
  return p;
}

// One phantom with the default script, shared by the test cases below.
const std::string& DefaultPhantom() {
  static const std::string out = [] {
    const std::string dir = testing::FreshDir("cli_phantom");
    const auto r = RunHemiface("phantom --out '" + dir + "'");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find(dir + "/video.avi") != std::string::npos);
    CHECK(r.output.find(dir + "/truth.csv") != std::string::npos);
    return dir;
  }();
  return out;
}

// `hemiface measure` over the phantom's video with extra arguments; the folder of results. In
// the image plane (--pose-correction none): the phantom warps a flat photo, which has no 3-D
// pose to correct (frontalising it as a head would, e.g. undoing the perspective of a head
// moved sideways, adds asymmetry the photo does not have: up to 0.025 during the pan).
std::string MeasurePhantom(const std::string& name, const std::string& arguments) {
  const std::string dir = testing::FreshDir(name);
  const auto r = RunHemiface("measure '" + DefaultPhantom() + "/video.avi' " + arguments + " --pose-correction none --out '" +
                             dir + "' --quiet");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  return dir;
}

// The ground truth replayed over the phantom's video.
const std::string& ReplayResults() {
  static const std::string dir =
      MeasurePhantom("cli_phantom_replay",
                     "--tracker replay --landmarks '" + DefaultPhantom() + "/landmarks.csv' --measure all --neutral-frame 0");
  return dir;
}

// The dlib tracker over the phantom's video, with the 7-box ensemble (its steadiest
// landmarks), every measure, the first (neutral) frame as neutral.
const std::string& DlibResults() {
  static const std::string dir = MeasurePhantom("cli_phantom_dlib", "--dlib-box-samples 7 --measure all --neutral-frame 0");
  return dir;
}

// The 51 inner landmarks: brows, eyes, nose and mouth, without the 17 jaw-contour points.
constexpr const char* kInnerRegions = "brows,eyes,nose,mouth";

// Procrustes asymmetry of the inner landmarks only, from the landmarks of `results` replayed.
std::string InnerResults(const std::string& name, const std::string& landmarks) {
  return MeasurePhantom(name, std::string("--tracker replay --landmarks '") + landmarks + "' --procrustes-regions " + kInnerRegions);
}

struct Agreement {
  double pearson, slope;
};

// procrustes_asym measured in `results` against the injected asymmetry, over all frames.
Agreement Compare(const std::string& results) {
  const std::vector<double> injected = testing::ReadCsvColumn(DefaultPhantom() + "/truth.csv", "injected_asym");
  const std::vector<double> measured = testing::ReadCsvColumn(results + "/frames.csv", "procrustes_asym");
  REQUIRE(measured.size() == injected.size());
  for (double m : measured) REQUIRE(std::isfinite(m));  // every frame tracked
  return {PearsonCorrelation(injected, measured), LeastSquaresSlope(injected, measured)};
}

void ExpectError(const std::string& args, int code, const std::string& text) {
  hemiface::testing::ExpectOneLineError(args, code, text);
}

}  // namespace

TEST_CASE("phantom writes the video, ground truth, injected asymmetry and settings") {
  const std::string dir = DefaultPhantom();
  const nlohmann::json settings = ReadJson(dir + "/phantom.json");
  CHECK(settings["command"] == "phantom");
  CHECK(settings["frames"] == kFrames);
  CHECK(settings["fps"] == 25.0);
  CHECK(settings["script"]["text"] == kDefaultPhantomScript);
  CHECK(settings["script"]["segments"].size() == 7);
  CHECK(settings["image"]["path"] == testing::GraceHopperPhoto());
  CHECK(settings["image"]["sha256"] == Sha256OfFile(testing::GraceHopperPhoto()));
  CHECK(settings["photo_landmarks"]["kind"] == "tracker");
  CHECK(settings["photo_landmarks"]["settings"]["model_sha256"].get<std::string>().size() == 64);
  CHECK(settings["neutral"]["symmetrised"] == true);
  CHECK(settings["model"]["smile_out"] == 0.16);
  const std::string codec = settings["video"]["codec"];
  MESSAGE("phantom video codec: " << codec);
  CHECK((codec == "FFV1" || codec == "MJPG"));

  // landmarks.csv: hemiface's frames.csv format without measures, every frame tracked.
  CsvReader landmarks(dir + "/landmarks.csv");
  CHECK(landmarks.header().size() == 4 + 136);
  std::vector<std::string> fields;
  REQUIRE(landmarks.Next(&fields));
  const Points neutral = PointsFromJson(settings["neutral"]["points"]);
  for (int i = 0; i < 68; ++i) {
    CHECK(std::stod(fields[static_cast<size_t>(4 + i)]) == doctest::Approx(neutral(i, 0)).epsilon(1e-6));
    CHECK(std::stod(fields[static_cast<size_t>(4 + 68 + i)]) == doctest::Approx(neutral(i, 1)).epsilon(1e-6));
  }
  const std::vector<double> success = testing::ReadCsvColumn(dir + "/landmarks.csv", "success");
  CHECK(success.size() == kFrames);
  CHECK(std::count(success.begin(), success.end(), 1.0) == kFrames);
  CHECK(testing::ReadCsvColumn(dir + "/landmarks.csv", "confidence").back() == 1.0);

  // truth.csv: one row per frame; symmetric, neutral and pan frames inject nothing.
  CsvReader truth(dir + "/truth.csv");
  CHECK(truth.header() == std::vector<std::string>{"frame", "timestamp", "segment", "expression", "side", "amount_left",
                                                    "amount_right", "pan_x", "pan_y", "injected_asym"});
  std::vector<std::vector<std::string>> rows;
  while (truth.Next(&fields)) rows.push_back(fields);
  REQUIRE(rows.size() == kFrames);
  CHECK(rows[0][3] == "neutral");
  CHECK(rows[50][3] == "smile");
  CHECK(rows[50][4] == "both");
  CHECK(rows[100][4] == "left");
  CHECK(rows[100][5] == "1.000000");
  CHECK(rows[100][6] == "0.000000");
  CHECK(rows[150][4] == "right");
  CHECK(rows[200][3] == "brow");
  CHECK(rows[250][3] == "eye_close");
  CHECK(rows[349][3] == "pan");
  CHECK(std::stod(rows[349][7]) == doctest::Approx(60 * 74.0 / 75.0));
  const std::vector<double> injected = testing::ReadCsvColumn(dir + "/truth.csv", "injected_asym");
  for (int k : {0, 24, 50, 300, 349}) CHECK(injected[static_cast<size_t>(k)] < 1e-12);
  CHECK(injected[100] > 0.01);
  CHECK(injected[150] == doctest::Approx(injected[100]));  // mirror images on a symmetric face
  CHECK(injected[200] > 0.01);
  CHECK(injected[250] > 0.005);
}

TEST_CASE("the phantom video decodes with FFmpeg: every frame, and FFV1 is lossless") {
  const std::string dir = DefaultPhantom();
  cv::VideoCapture capture(dir + "/video.avi", cv::CAP_FFMPEG);
  REQUIRE(capture.isOpened());
  CHECK(capture.get(cv::CAP_PROP_FPS) == doctest::Approx(25));
  const nlohmann::json settings = ReadJson(dir + "/phantom.json");
  const PhantomRenderer renderer(cv::imread(testing::GraceHopperPhoto()), PointsFromJson(settings["photo_landmarks"]["points"]));
  const PhantomScript script = ParsePhantomScript(kDefaultPhantomScript, "default");
  cv::Mat frame;
  int frames = 0;
  double worst = 0;
  while (capture.read(frame)) {
    REQUIRE(frame.size() == cv::Size(512, 600));
    if (frames % 50 == 0) {
      cv::Mat difference;
      cv::absdiff(frame, renderer.Render(PhantomStateAt(script, frames)), difference);
      double m = 0;
      cv::minMaxLoc(difference.reshape(1), nullptr, &m);
      worst = std::max(worst, m);
    }
    ++frames;
  }
  CHECK(frames == kFrames);
  MESSAGE("largest difference between decoded and rendered frames: " << worst);
  if (settings["video"]["codec"] == "FFV1") CHECK(worst == 0);
  else CHECK(worst < 40);
}

TEST_CASE("replaying the ground truth: the measured asymmetry follows the injected one") {
  const Agreement a = Compare(ReplayResults());
  // The slope is about 2 rather than 1: injected_asym halves each pair's difference (each
  // side's distance from the symmetric shape), the Procrustes residual is the whole
  // left-to-mirrored-right distance, less what the rigid alignment absorbs.
  MESSAGE("replayed ground truth: Pearson " << a.pearson << ", slope " << a.slope);
  CHECK(a.pearson >= 0.98);
  const std::vector<double> measured = testing::ReadCsvColumn(ReplayResults() + "/frames.csv", "procrustes_asym");
  CHECK(measured[0] < 1e-6);  // the symmetrised neutral face
}

// Through dlib the bar is Pearson >= 0.90. With the 7-box ensemble this phantom
// gives 0.68 on all 68 points and 0.93 on the 51 inner ones (0.37 and 0.77 with the default
// single box), but the inner value is not robust: a phantom from photo landmarks about 2 px
// different gives 0.86 and 0.89 (measured 2026-12-15; bench/phantom_validation.sh also
// measures phantoms of faces68 photos, which dlib was trained on: 0.80-0.96 on all points).
// So with the pretrained model the bar is NOT met on the face dlib has not seen; it is met
// with a person-specific model (the next test; docs/validation.md). dlib's
// pretrained shape prior spreads a one-sided expression
// over both sides, unequally by expression (inner points, 7 boxes, slope against the
// truth's: a brow raise 19%, a closing eye 27%, a right smile 29%, a left smile 42%), so no
// single line fits all frames; and the 17 jaw-contour points, which dlib places along the
// contour, carry much of its frame-to-frame noise. What this test holds: the tracker's
// asymmetry rises with the injected one (floors below the values measured on this phantom)
// and it pulls toward symmetry (slope below half the truth's).
TEST_CASE("through the dlib tracker: measured asymmetry against injected") {
  const Agreement replay = Compare(ReplayResults());
  const Agreement dlib = Compare(DlibResults());
  MESSAGE("dlib, all 68 points: Pearson " << dlib.pearson << ", slope " << dlib.slope << " (replayed ground truth: slope "
                                          << replay.slope << "); dlib sees " << dlib.slope / replay.slope << " of the injected asymmetry");
  CHECK(dlib.pearson >= 0.6);
  CHECK(dlib.slope < 0.5 * replay.slope);  // the tracker pulls landmarks towards symmetry

  const Agreement replay_inner = Compare(InnerResults("cli_phantom_replay_inner", DefaultPhantom() + "/landmarks.csv"));
  const Agreement dlib_inner = Compare(InnerResults("cli_phantom_dlib_inner", DlibResults() + "/frames.csv"));
  MESSAGE("dlib, 51 inner points: Pearson " << dlib_inner.pearson << ", slope " << dlib_inner.slope
                                           << " (replayed ground truth: Pearson " << replay_inner.pearson << ", slope "
                                           << replay_inner.slope << "); dlib sees " << dlib_inner.slope / replay_inner.slope
                                           << " of the injected asymmetry");
  CHECK(replay_inner.pearson >= 0.98);
  CHECK(dlib_inner.pearson >= 0.8);
  CHECK(dlib_inner.slope < 0.5 * replay_inner.slope);
}

// The report's answer to a pretrained tracker's pull toward symmetry is a model of the one
// subject, trained on ~20 hand-annotated frames of their video. Here the dlib tracker runs
// with such a model: 20 evenly spaced frames of the phantom, annotated with their true
// landmarks (what careful hand annotation gives), train a dlib shape predictor (`hemiface
// train --tracker dlib`, defaults). The bar (Pearson >= 0.90) is held on all 68 points, on the
// inner 51, and on the 330 frames that were not annotated. Measured 2026-12-15: Pearson
// 0.996 on all points, on the inner ones and on the frames not annotated; slope 1.55
// against the truth's 1.76 (88%). Such a model only knows the expressions it was shown
// (docs/validation.md: trained without the frames of the brow raise, it misses it).
TEST_CASE("through the dlib tracker with a person-specific model: measured asymmetry against injected") {
  const std::string dir = testing::FreshDir("cli_phantom_personal");
  auto r = RunHemiface("select-frames '" + DefaultPhantom() + "/video.avi' --rule even --count 20 --annotate replay --landmarks '" +
                       DefaultPhantom() + "/landmarks.csv' --out '" + dir + "/keys'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  r = RunHemiface("train --tracker dlib --images '" + dir + "/keys' --out '" + dir + "/face.dat'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  const std::string results = MeasurePhantom("cli_phantom_personal_dlib", "--model '" + dir + "/face.dat'");
  const Agreement replay = Compare(ReplayResults());
  const Agreement personal = Compare(results);
  MESSAGE("dlib with the person-specific model, all 68 points: Pearson " << personal.pearson << ", slope " << personal.slope
                                                                          << " (replayed ground truth: slope " << replay.slope
                                                                          << "); it sees " << personal.slope / replay.slope
                                                                          << " of the injected asymmetry");
  CHECK(personal.pearson >= 0.90);
  CHECK(personal.slope > 0.7 * replay.slope);  // far less pull toward symmetry than the pretrained model's

  const Agreement personal_inner = Compare(InnerResults("cli_phantom_personal_inner", results + "/frames.csv"));
  MESSAGE("dlib with the person-specific model, 51 inner points: Pearson " << personal_inner.pearson << ", slope "
                                                                            << personal_inner.slope);
  CHECK(personal_inner.pearson >= 0.90);

  // The frames nobody annotated.
  std::vector<bool> trained(kFrames, false);
  const nlohmann::json selection = ReadJson(dir + "/keys/selection.json");
  for (const auto& f : selection["frames"]) trained[f["frame"].get<size_t>()] = true;
  const std::vector<double> injected = testing::ReadCsvColumn(DefaultPhantom() + "/truth.csv", "injected_asym");
  const std::vector<double> measured = testing::ReadCsvColumn(results + "/frames.csv", "procrustes_asym");
  std::vector<double> unseen_injected, unseen_measured;
  for (size_t k = 0; k < injected.size(); ++k) {
    if (trained[k]) continue;
    unseen_injected.push_back(injected[k]);
    unseen_measured.push_back(measured[k]);
  }
  REQUIRE(unseen_injected.size() == kFrames - 20);
  const double unseen = PearsonCorrelation(unseen_injected, unseen_measured);
  MESSAGE("on the " << unseen_injected.size() << " frames not annotated: Pearson " << unseen);
  CHECK(unseen >= 0.90);
}

namespace {

// Frames of the default phantom where only one side shows an expression at >= `amount`.
std::vector<size_t> OneSidedFrames(bool left, double amount) {
  const std::vector<double> a_left = testing::ReadCsvColumn(DefaultPhantom() + "/truth.csv", "amount_left");
  const std::vector<double> a_right = testing::ReadCsvColumn(DefaultPhantom() + "/truth.csv", "amount_right");
  std::vector<size_t> frames;
  for (size_t k = 0; k < a_left.size(); ++k)
    if ((left ? a_left[k] : a_right[k]) >= amount && (left ? a_right[k] : a_left[k]) == 0) frames.push_back(k);
  return frames;
}

double ShareGreater(const std::string& results, const std::vector<size_t>& frames, const std::string& a, const std::string& b) {
  const std::vector<double> va = testing::ReadCsvColumn(results + "/frames.csv", a);
  const std::vector<double> vb = testing::ReadCsvColumn(results + "/frames.csv", b);
  size_t greater = 0;
  for (size_t k : frames) greater += va[k] > vb[k] ? 1 : 0;
  return static_cast<double>(greater) / static_cast<double>(frames.size());
}

double MeanOver(const std::string& results, const std::vector<size_t>& frames, const std::string& column) {
  const std::vector<double> v = testing::ReadCsvColumn(results + "/frames.csv", column);
  double sum = 0;
  for (size_t k : frames) sum += v[k];
  return sum / static_cast<double>(frames.size());
}

}  // namespace

TEST_CASE("movement: the left half moves more on left-only frames, the right on right-only frames") {
  const std::vector<size_t> left = OneSidedFrames(true, 0.2), right = OneSidedFrames(false, 0.2);
  REQUIRE(left.size() > 20);
  REQUIRE(right.size() > 20);
  // Exact landmarks: every one-sided frame.
  CHECK(ShareGreater(ReplayResults(), left, "movement_left", "movement_right") == 1.0);
  CHECK(ShareGreater(ReplayResults(), right, "movement_right", "movement_left") == 1.0);
  const double dlib_left = ShareGreater(DlibResults(), left, "movement_left", "movement_right");
  const double dlib_right = ShareGreater(DlibResults(), right, "movement_right", "movement_left");
  MESSAGE("dlib: left half moves more on " << dlib_left << " of left-only frames, right half on " << dlib_right
                                            << " of right-only frames");
  CHECK(dlib_left > 0.5);
  CHECK(dlib_right > 0.5);
}

TEST_CASE("texture: one-sided expressions raise texture asymmetry above the neutral frames") {
  std::vector<size_t> one_sided = OneSidedFrames(true, 0.5);
  const std::vector<size_t> right = OneSidedFrames(false, 0.5);
  one_sided.insert(one_sided.end(), right.begin(), right.end());
  const std::vector<double> segment = testing::ReadCsvColumn(DefaultPhantom() + "/truth.csv", "segment");
  std::vector<size_t> neutral;
  for (size_t k = 0; k < segment.size(); ++k)
    if (segment[k] == 0) neutral.push_back(k);
  REQUIRE(neutral.size() >= 10);
  auto compare = [&](const std::string& results, const char* name) {
    const double raised = MeanOver(results, one_sided, "texture_asym_mean");
    const double rest = MeanOver(results, neutral, "texture_asym_mean");
    MESSAGE(std::string(name) << ": texture asymmetry " << raised << " grey levels on one-sided frames, " << rest << " on neutral frames");
    return raised - rest;
  };
  // Through dlib, whose landmarks follow only part of the expression, the texture measure
  // sees what the landmarks missed.
  CHECK(compare(DlibResults(), "dlib") > 0.5);
  // With the exact landmarks the canonical warp undoes the phantom's warp completely: a purely
  // geometric expression leaves no texture asymmetry once shape is normalised away.
  CHECK(std::abs(compare(ReplayResults(), "replayed ground truth")) < 0.5);
}

TEST_CASE("phantom from given landmarks, short script, photo asymmetry kept") {
  const std::string dir = testing::FreshDir("cli_phantom_pts");
  WritePts(dir + "/face.pts", testing::RealFace68());
  std::ofstream(dir + "/script.txt") << "fps 10\n0.5 smile side=left amount=0.5\n0.3 pan dx=-9 dy=3\n";
  const auto r = RunHemiface("phantom --script '" + dir + "/script.txt' --landmarks '" + dir + "/face.pts' --no-symmetrise --out '" +
                             dir + "/out'");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json settings = ReadJson(dir + "/out/phantom.json");
  CHECK(settings["frames"] == 8);
  CHECK(settings["photo_landmarks"]["kind"] == "pts");
  CHECK(settings["photo_landmarks"]["sha256"] == Sha256OfFile(dir + "/face.pts"));
  CHECK(settings["neutral"]["symmetrised"] == false);
  CHECK(settings["script"]["source"] == dir + "/script.txt");
  const std::vector<double> x48 = testing::ReadCsvColumn(dir + "/out/landmarks.csv", "x_48");
  REQUIRE(x48.size() == 8);
  CHECK(x48[0] == doctest::Approx(testing::RealFace68()(48, 0)));
  CHECK(x48[7] == doctest::Approx(testing::RealFace68()(48, 0) - 9 * 2.0 / 3.0));
  CHECK(testing::ReadCsvColumn(dir + "/out/truth.csv", "pan_y")[7] == doctest::Approx(2));

  // An existing phantom is not replaced without --overwrite.
  ExpectError("phantom --script '" + dir + "/script.txt' --landmarks '" + dir + "/face.pts' --out '" + dir + "/out'", kOutput,
              "already holds a phantom; pass --overwrite");
  CHECK(RunHemiface("phantom --script '" + dir + "/script.txt' --landmarks '" + dir + "/face.pts' --out '" + dir +
                    "/out' --overwrite")
            .exit_code == 0);
}

TEST_CASE("bad phantom inputs: one line, a distinct exit code") {
  const std::string dir = testing::FreshDir("cli_phantom_bad");
  std::ofstream(dir + "/frown.txt") << "fps 25\n# a frown\n1 frown side=left\n";
  ExpectError("phantom --script '" + dir + "/frown.txt' --out '" + dir + "/o1'", kData,
              "'" + dir + "/frown.txt' line 3: unknown expression 'frown'; known: blend, brow, eye_close, mouth_pull, neutral, pan, smile, turn");
  CHECK_FALSE(std::filesystem::exists(dir + "/o1"));  // nothing is written for a failed start
  ExpectError("phantom --image '" + dir + "/absent.jpg' --out '" + dir + "/o2'", kInput,
              "cannot read image '" + dir + "/absent.jpg'");
  std::ofstream(dir + "/text.jpg") << "not an image\n";
  ExpectError("phantom --image '" + dir + "/text.jpg' --out '" + dir + "/o3'", kInput, "not an image OpenCV can decode");
  ExpectError("phantom --script '" + dir + "/absent.txt' --out '" + dir + "/o4'", kInput, "cannot read script");
  ExpectError("phantom --scrpit x --out '" + dir + "/o5'", kUsage, "unknown option '--scrpit'; did you mean '--script'?");
  ExpectError("phantom", kUsage, "missing --out DIR");
  ExpectError("phantom extra --out '" + dir + "/o6'", kUsage, "too many arguments");
  std::ofstream(dir + "/big.txt") << "2 smile side=right amount=4\n";
  WritePts(dir + "/face.pts", testing::RealFace68());
  ExpectError("phantom --script '" + dir + "/big.txt' --landmarks '" + dir + "/face.pts' --out '" + dir + "/o7'", kData,
              "turns the warp's triangle");
  std::ofstream(dir + "/short.pts") << "1 2\n3 4\n";
  ExpectError("phantom --landmarks '" + dir + "/short.pts' --out '" + dir + "/o8'", kData, "short.pts");
  CHECK(RunHemiface("phantom --help").output.find("--landmarks") != std::string::npos);
  CHECK(RunHemiface("--help").output.find("phantom") != std::string::npos);
}
