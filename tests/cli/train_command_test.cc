// Integration: the person-specific workflow on the demo video (select-frames --annotate dlib,
// train --tracker aam, measure --tracker aam), and train's bad inputs.

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/support/test_support.h"

using hemiface::testing::ExpectOneLineError;
using hemiface::testing::ReadCsvColumn;
using hemiface::testing::RunHemiface;

namespace {

std::string Demo() { return "'" + hemiface::testing::DemoVideo() + "'"; }

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

}  // namespace

TEST_CASE("a person-specific AAM from 10 dlib-annotated keyframes tracks every frame of the demo video") {
  const std::string dir = hemiface::testing::FreshDir("cli_train_aam");
  auto r = RunHemiface("select-frames " + Demo() + " --count 10 --annotate dlib --out '" + dir + "/keys'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  r = RunHemiface("train --tracker aam --images '" + dir + "/keys' --out '" + dir + "/face.aam'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  const nlohmann::json trained = ReadJson(dir + "/face.aam.json");
  CHECK(trained["images"]["annotated"].get<int>() >= 8);
  CHECK(trained["box_relation"]["faces"].get<int>() >= 8);  // the detector found the face in the keyframes
  CHECK(trained["model"]["levels"].size() == 3);

  for (const std::string fitter : {"project-out", "regression"}) {
    CAPTURE(fitter);
    const std::string out = dir + "/aam_" + fitter;
    r = RunHemiface("measure " + Demo() + " --tracker aam --model '" + dir + "/face.aam' --aam-fitter " + fitter +
                    " --measure all -q --out '" + out + "'");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    const nlohmann::json summary = ReadJson(out + "/summary.json");
    CHECK(summary["frames"]["total"] == 250);
    CHECK(summary["frames"]["success"] == 250);
    CHECK(summary["tracker"]["settings"]["fitter"] == fitter);
    CHECK(summary["tracker"]["settings"]["model_sha256"] == trained["model"]["sha256"]);
    // Every measure has a value on every frame.
    for (const char* column : {"procrustes_asym", "texture_asym_mean", "movement"}) {
      const std::vector<double> values = ReadCsvColumn(out + "/frames.csv", column);
      CHECK(std::count_if(values.begin(), values.end(), [](double v) { return std::isfinite(v); }) == 250);
    }
  }

  // Landmarks against the dlib tracker on the same video: the frames the model was not
  // trained on agree as well as those it was.
  r = RunHemiface("measure " + Demo() + " -q --out '" + dir + "/dlib'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  const nlohmann::json keys = ReadJson(dir + "/keys/selection.json");
  std::vector<bool> keyframe(250, false);
  for (const auto& f : keys["frames"]) keyframe[f["frame"].get<size_t>()] = true;
  const std::vector<hemiface::Points> dlib = hemiface::testing::ReadFrameLandmarks(dir + "/dlib/frames.csv");
  REQUIRE(dlib.size() == 250);
  for (const std::string fitter : {"project-out", "regression"}) {
    CAPTURE(fitter);
    const std::vector<hemiface::Points> aam = hemiface::testing::ReadFrameLandmarks(dir + "/aam_" + fitter + "/frames.csv");
    REQUIRE(aam.size() == 250);
    double sum = 0, worst = 0;
    int unseen = 0;
    for (size_t f = 0; f < 250; ++f) {
      if (keyframe[f]) continue;
      REQUIRE(aam[f].rows() == 68);
      REQUIRE(dlib[f].rows() == 68);
      const double error = (aam[f] - dlib[f]).rowwise().norm().mean() / (dlib[f].row(36) - dlib[f].row(45)).norm();
      sum += error;
      worst = std::max(worst, error);
      ++unseen;
    }
    MESSAGE("AAM (" << fitter << ") vs dlib on " << unseen << " frames not in training: mean NME " << sum / unseen << ", max "
                    << worst);
    CHECK(sum / unseen < 0.03);
    CHECK(worst < 0.08);
  }
}

TEST_CASE("train refuses bad input with one line and its exit code") {
  const std::string dir = hemiface::testing::FreshDir("cli_train_bad");
  ExpectOneLineError("train --images '" + dir + "' --out '" + dir + "/m.aam'", 2, "missing --tracker");
  ExpectOneLineError("train --tracker dlib --images '" + dir + "' --out '" + dir + "/m.aam'", 2,
                     "cannot train tracker 'dlib'; trainable: aam");
  ExpectOneLineError("train --tracker aam --out '" + dir + "/m.aam'", 2, "missing --images");
  ExpectOneLineError("train --tracker aam --images '" + dir + "/absent' --out '" + dir + "/m.aam'", 3, "is not a folder");
  ExpectOneLineError("train --tracker aam --images '" + dir + "' --out '" + dir + "/m.aam'", 6, "0 annotated images");
  ExpectOneLineError("train --tracker aam --images '" + dir + "' --aam-levels 9 --out '" + dir + "/m.aam'", 2,
                     "levels must be in [1, 4]");
  // A .pts with a wrong point count names the file.
  std::filesystem::copy_file(hemiface::testing::GraceHopperPhoto(), dir + "/a.jpg");
  std::filesystem::copy_file(hemiface::testing::GraceHopperPhoto(), dir + "/b.jpg");
  {
    std::ofstream pts(dir + "/a.pts");
    pts << "1 2\n3 4\n";
  }
  ExpectOneLineError("train --tracker aam --images '" + dir + "' --out '" + dir + "/m.aam'", 6, "a.pts");
  CHECK_FALSE(std::filesystem::exists(dir + "/m.aam"));
}
