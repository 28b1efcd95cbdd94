// `hemiface phantom` with a 3-D script: a head that turns, blendshapes on one side, the true
// pose written with the landmarks; bad 3-D scripts refused before anything is written.

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/videoio.hpp>

#include "framework/phantom/phantom_script.h"
#include "tests/support/test_support.h"

namespace hemiface {
namespace {

using testing::ExpectOneLineError;
using testing::ReadCsvColumn;
using testing::RunHemiface;

constexpr int kUsage = 2, kData = 6;

std::string WriteScript(const std::string& dir, const std::string& text) {
  const std::string path = dir + "/script.txt";
  std::ofstream(path) << text;
  return path;
}

TEST_CASE("a 3-D script: the head turns, a smile on one side, the true pose beside the landmarks") {
  const std::string dir = testing::FreshDir("cli_phantom_3d");
  const std::string script = WriteScript(dir,
                                         "fps 25\n"
                                         "1.0 turn yaw=30 pitch=-10\n"
                                         "1.0 smile side=left amount=1\n"
                                         "0.6 blend mouthSmile_R=0.5 browInnerUp_L=0.4\n");
  const auto r = RunHemiface("phantom --script '" + script + "' --out '" + dir + "/out'");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("65 frames at 25 fps, 512x600") != std::string::npos);
  const nlohmann::json settings = testing::ReadJsonFile(dir + "/out/phantom.json");
  CHECK(settings["render"] == "3d");
  CHECK(settings["renderer"]["symmetrised"] == true);
  CHECK(settings["script"]["segments"][0]["yaw"] == 30);
  CHECK(settings["script"]["segments"][2]["blend"]["browInnerUp_L"] == 0.4);
  // The truth: the turn reaches its angles and keeps them; the turn injects nothing, the smile does.
  const std::vector<double> yaw = ReadCsvColumn(dir + "/out/truth.csv", "yaw_deg");
  const std::vector<double> pitch = ReadCsvColumn(dir + "/out/truth.csv", "pitch_deg");
  const std::vector<double> injected = ReadCsvColumn(dir + "/out/truth.csv", "injected_asym");
  REQUIRE(yaw.size() == 65);
  CHECK(yaw[0] == 0);
  CHECK(yaw[12] == doctest::Approx(30 * 12 / 25.0));
  CHECK(yaw[40] == 30);
  CHECK(pitch[40] == -10);
  CHECK(injected[20] == 0);
  CHECK(injected[37] > 0.015);  // the smile's peak
  CHECK(injected[58] > 0.005);  // the blend's
  // landmarks.csv carries the true pose with OpenFace's names.
  const std::vector<double> ry = ReadCsvColumn(dir + "/out/landmarks.csv", "pose_Ry");
  CHECK(ry[40] == doctest::Approx(30 * 3.14159265358979 / 180).epsilon(1e-6));
  cv::VideoCapture video(dir + "/out/video.avi");
  CHECK(video.get(cv::CAP_PROP_FRAME_WIDTH) == 512);
  int frames = 0;
  for (cv::Mat frame; video.read(frame);) ++frames;
  CHECK(frames == 65);
  // Replayed through the pose step, its fit is compared with the true pose.
  const auto m = RunHemiface("measure '" + dir + "/out/video.avi' --tracker replay --landmarks '" + dir +
                             "/out/landmarks.csv' -m procrustes --quiet --no-report --out '" + dir + "/replay'");
  INFO(m.output);
  REQUIRE(m.exit_code == 0);
  const nlohmann::json agreement = testing::ReadJsonFile(dir + "/replay/summary.json")["pose"]["run_counts"]["reported_pose"];
  MESSAGE("the pose step on the replayed truth: " << agreement.dump());
  CHECK(agreement["frames"] == 65);
  CHECK(agreement["pose_Ry"]["mean_abs_difference_deg"].get<double>() < 2);
  CHECK(agreement["pose_Ry"]["pearson"].get<double>() > 0.99);
}

TEST_CASE("bad 3-D scripts and options: one line naming the file and line, nothing written") {
  const std::string dir = testing::FreshDir("cli_phantom_3d_bad");
  const std::string out = dir + "/out";
  auto expect = [&](const std::string& text, int code, const std::string& message, const std::string& extra = "") {
    const std::string script = WriteScript(dir, text);
    ExpectOneLineError("phantom --script '" + script + "' --out '" + out + "'" + extra, code, message);
    CHECK_FALSE(std::filesystem::exists(out));
  };
  expect("1 turn yaw=70\n", kData, "script.txt' line 1: yaw must be within +-60 degrees");
  expect("1 neutral\n1 blend mouthGrin_L=0.5\n", kData, "script.txt' line 2: unknown blendshape 'mouthGrin_L'");
  expect("1 blend mouthSmile_L=1.5\n", kData, "script.txt' line 1: blendshape weight mouthSmile_L must be in [0, 1]");
  expect("1 turn\n", kData, "script.txt' line 1: turn needs yaw=, pitch= or roll=");
  expect("1 turn yaw=10\n1 smile side=left amount=1.5\n", kData,
         "script.txt' line 2: smile amount must be <= 1 in a 3-D phantom");
  expect("1 turn yaw=10\n", kUsage, "turns the head or uses blendshapes, which needs --render 3d", " --render 2d");
  expect("1 smile\n", kUsage, "--face3d is for 3-D phantoms", " --face3d /tmp");
  ExpectOneLineError("phantom --render 4d --out '" + out + "'", kUsage, "--render: expected auto, 2d or 3d");
  ExpectOneLineError("phantom --render 3d --face3d /nonexistent --out '" + out + "'", 3, "has no face_mesh_shapes folder");
  CHECK_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace hemiface
