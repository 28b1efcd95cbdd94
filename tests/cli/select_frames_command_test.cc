// Integration: `hemiface select-frames` on the demo video.

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "framework/io/pts_io.h"
#include "tests/support/test_support.h"

using hemiface::testing::RunHemiface;

TEST_CASE("select-frames keeps about N frames of the demo video and annotates them with dlib") {
  const std::string out = hemiface::testing::FreshDir("cli_select_frames");
  const auto r = RunHemiface("select-frames '" + hemiface::testing::DemoVideo() + "' --count 8 --annotate dlib --out '" + out + "'");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  std::ifstream in(out + "/selection.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  const auto& frames = s["frames"];
  CHECK(frames.size() >= 6);
  CHECK(frames.size() <= 10);
  CHECK(frames[0]["frame"] == 0);
  CHECK(s["video"]["frames"] == 250);
  CHECK(s["annotation"]["annotated"] == frames.size());  // the face is in every frame
  int64_t previous = -1;
  for (const auto& f : frames) {
    CHECK(f["frame"].get<int64_t>() > previous);
    previous = f["frame"].get<int64_t>();
    const cv::Mat image = cv::imread(out + "/" + f["image"].get<std::string>());
    CHECK(image.cols == 640);
    CHECK(image.rows == 360);
    const hemiface::Points points = hemiface::ReadPts(out + "/" + f["landmarks"].get<std::string>(), 68);
    CHECK(points.col(0).minCoeff() > 0);
    CHECK(points.col(0).maxCoeff() < 640);
  }
  // The same selection is not overwritten without --overwrite.
  hemiface::testing::ExpectOneLineError("select-frames '" + hemiface::testing::DemoVideo() + "' --out '" + out + "'", 5,
                                        "already holds a selection; pass --overwrite");
}

TEST_CASE("select-frames --rule even, annotated from a landmark file") {
  const std::string dir = hemiface::testing::FreshDir("cli_select_frames_even");
  const std::string demo = "'" + hemiface::testing::DemoVideo() + "'";
  auto r = RunHemiface("measure " + demo + " -q --no-report --out '" + dir + "/tracked'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  r = RunHemiface("select-frames " + demo + " --rule even --count 5 --annotate replay --landmarks '" + dir +
                  "/tracked/frames.csv' --out '" + dir + "/keys'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  CHECK(r.output.find("kept 5 of 250 frames (evenly spaced), 5 annotated by replay") != std::string::npos);
  const nlohmann::json s = hemiface::testing::ReadJsonFile(dir + "/keys/selection.json");
  CHECK(s["tolerance"].is_null());
  const std::vector<hemiface::Points> tracked = hemiface::testing::ReadFrameLandmarks(dir + "/tracked/frames.csv");
  REQUIRE(s["frames"].size() == 5);
  const int64_t expected[] = {0, 62, 125, 187, 249};
  for (size_t i = 0; i < 5; ++i) {
    const auto& f = s["frames"][i];
    CHECK(f["frame"] == expected[i]);
    // The .pts holds that frame's row of the file (written 1-based, read back 0-based).
    const hemiface::Points points = hemiface::ReadPts(dir + "/keys/" + f["landmarks"].get<std::string>(), 68);
    CHECK((points - tracked[static_cast<size_t>(expected[i])]).cwiseAbs().maxCoeff() < 1e-3);
  }
}

TEST_CASE("select-frames bad inputs: one line, a distinct exit code") {
  const std::string out = hemiface::testing::FreshDir("cli_select_frames_bad");
  const std::string demo = "'" + hemiface::testing::DemoVideo() + "'";
  hemiface::testing::ExpectOneLineError("select-frames " + demo + " --count 0 --out '" + out + "'", 2, "--count must be >= 1");
  hemiface::testing::ExpectOneLineError("select-frames '" + out + "/absent.mp4' --out '" + out + "'", 3, "does not exist");
  hemiface::testing::ExpectOneLineError("select-frames " + demo + " --annotate dlb --out '" + out + "'", 2,
                                        "unknown tracker 'dlb'; known: aam, asm, dlib, replay");
  hemiface::testing::ExpectOneLineError("select-frames " + demo, 2, "missing --out");
  hemiface::testing::ExpectOneLineError("select-frames " + demo + " --rule random --out '" + out + "'", 2,
                                        "--rule must be appearance or even, got 'random'");
  hemiface::testing::ExpectOneLineError("select-frames " + demo + " --landmarks x.csv --out '" + out + "'", 2,
                                        "--landmarks needs --annotate replay");
  hemiface::testing::ExpectOneLineError("select-frames " + demo + " --annotate replay --out '" + out + "'", 2,
                                        "--annotate replay needs --landmarks FILE");
}
