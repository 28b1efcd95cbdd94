// Integration: the person-specific workflow on the demo video (select-frames --annotate dlib,
// train --tracker aam|asm|dlib, measure --tracker aam|asm|dlib --model), and train's bad inputs.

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

nlohmann::json ReadJson(const std::string& path) { return hemiface::testing::ReadJsonFile(path); }

struct Agreement {
  double mean = 0, worst = 0;
  int frames = 0;
};

// NME of a tracker's landmarks against the dlib tracker's on the frames of the demo video
// that were not keyframes (selection.json of `keys`).
Agreement AgreementOnUnseen(const std::string& keys, const std::string& tracked, const std::string& dlib_csv) {
  const nlohmann::json selection = ReadJson(keys + "/selection.json");
  std::vector<bool> keyframe(250, false);
  for (const auto& f : selection["frames"]) keyframe[f["frame"].get<size_t>()] = true;
  const std::vector<hemiface::Points> dlib = hemiface::testing::ReadFrameLandmarks(dlib_csv);
  const std::vector<hemiface::Points> ours = hemiface::testing::ReadFrameLandmarks(tracked);
  REQUIRE(dlib.size() == 250);
  REQUIRE(ours.size() == 250);
  Agreement a;
  for (size_t f = 0; f < 250; ++f) {
    if (keyframe[f]) continue;
    REQUIRE(ours[f].rows() == 68);
    REQUIRE(dlib[f].rows() == 68);
    const double error = (ours[f] - dlib[f]).rowwise().norm().mean() / (dlib[f].row(36) - dlib[f].row(45)).norm();
    a.mean += error;
    a.worst = std::max(a.worst, error);
    ++a.frames;
  }
  a.mean /= std::max(1, a.frames);
  return a;
}

// Every measure has a value on every one of the demo's 250 frames.
void CheckAllMeasured(const std::string& out) {
  const nlohmann::json summary = ReadJson(out + "/summary.json");
  CHECK(summary["frames"]["total"] == 250);
  CHECK(summary["frames"]["success"] == 250);
  for (const char* column : {"procrustes_asym", "texture_asym_mean", "movement"}) {
    const std::vector<double> values = ReadCsvColumn(out + "/frames.csv", column);
    CHECK(std::count_if(values.begin(), values.end(), [](double v) { return std::isfinite(v); }) == 250);
  }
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
    CheckAllMeasured(out);
    const nlohmann::json summary = ReadJson(out + "/summary.json");
    CHECK(summary["tracker"]["settings"]["fitter"] == fitter);
    CHECK(summary["tracker"]["settings"]["model_sha256"] == trained["model"]["sha256"]);
  }

  // Landmarks against the dlib tracker on the same video: the frames the model was not
  // trained on agree as well as those it was.
  r = RunHemiface("measure " + Demo() + " -q --out '" + dir + "/dlib'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  for (const std::string fitter : {"project-out", "regression"}) {
    CAPTURE(fitter);
    const Agreement a = AgreementOnUnseen(dir + "/keys", dir + "/aam_" + fitter + "/frames.csv", dir + "/dlib/frames.csv");
    MESSAGE("AAM (" << fitter << ") vs dlib on " << a.frames << " frames not in training: mean NME " << a.mean << ", max "
                    << a.worst);
    CHECK(a.mean < 0.03);
    CHECK(a.worst < 0.08);
  }
}

TEST_CASE("a person-specific ASM from 10 dlib-annotated keyframes tracks every frame of the demo video") {
  const std::string dir = hemiface::testing::FreshDir("cli_train_asm");
  auto r = RunHemiface("select-frames " + Demo() + " --count 10 --annotate dlib --out '" + dir + "/keys'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  r = RunHemiface("train --tracker asm --images '" + dir + "/keys' --out '" + dir + "/face.asm'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  CHECK(r.output.find("trained asm on") != std::string::npos);
  const nlohmann::json trained = ReadJson(dir + "/face.asm.json");
  CHECK(trained["tracker"] == "asm");
  CHECK(trained["model"]["levels"].size() == 3);
  CHECK(trained["model"]["profile_length"] == 17);
  CHECK(trained["box_relation"]["faces"].get<int>() >= 8);

  r = RunHemiface("measure " + Demo() + " --tracker asm --model '" + dir + "/face.asm' --measure all -q --out '" + dir + "/asm'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  CheckAllMeasured(dir + "/asm");
  const nlohmann::json summary = ReadJson(dir + "/asm/summary.json");
  CHECK(summary["tracker"]["name"] == "asm");
  CHECK(summary["tracker"]["settings"]["model_sha256"] == trained["model"]["sha256"]);
  CHECK(summary["tracker"]["settings"]["run_counts"]["full_frame_detections"] == 1);

  r = RunHemiface("measure " + Demo() + " -q --out '" + dir + "/dlib'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  const Agreement a = AgreementOnUnseen(dir + "/keys", dir + "/asm/frames.csv", dir + "/dlib/frames.csv");
  MESSAGE("ASM vs dlib on " << a.frames << " frames not in training: mean NME " << a.mean << ", max " << a.worst);
  CHECK(a.mean < 0.04);
  CHECK(a.worst < 0.1);
}

TEST_CASE("a person-specific dlib shape predictor from 10 dlib-annotated keyframes tracks every frame of the demo video") {
  const std::string dir = hemiface::testing::FreshDir("cli_train_dlib");
  auto r = RunHemiface("select-frames " + Demo() + " --count 10 --annotate dlib --out '" + dir + "/keys'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  r = RunHemiface("train --tracker dlib --images '" + dir + "/keys' --out '" + dir + "/face.dat'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  CHECK(r.output.find("trained dlib on") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir + "/face.dat.partial"));
  const nlohmann::json trained = ReadJson(dir + "/face.dat.json");
  CHECK(trained["tracker"] == "dlib");
  CHECK(trained["model"]["format"] == "dlib shape_predictor");
  CHECK(trained["model"]["trees_per_level"] == 100);
  const int images = trained["images"]["annotated"].get<int>();
  CHECK(images >= 8);
  CHECK(trained["model"]["samples"] == 10 * images);
  // In-sample, but not zero: dlib's trainer takes whole-pixel annotations.
  MESSAGE("error on the training images: " << trained["model"]["training_error_px"].get<double>() << " px");
  CHECK(trained["model"]["training_error_px"].get<double>() > 0.05);
  CHECK(trained["model"]["training_error_px"].get<double>() < 1.0);

  // Same inputs, same model: the box jitter and dlib's trainer are seeded.
  r = RunHemiface("train --tracker dlib --images '" + dir + "/keys' --out '" + dir + "/again.dat'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  CHECK(ReadJson(dir + "/again.dat.json")["model"]["sha256"] == trained["model"]["sha256"]);

  r = RunHemiface("measure " + Demo() + " --model '" + dir + "/face.dat' --measure all -q --out '" + dir + "/ours'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  CheckAllMeasured(dir + "/ours");
  const nlohmann::json summary = ReadJson(dir + "/ours/summary.json");
  CHECK(summary["tracker"]["name"] == "dlib");
  CHECK(summary["tracker"]["settings"]["model_sha256"] == trained["model"]["sha256"]);

  r = RunHemiface("measure " + Demo() + " -q --out '" + dir + "/dlib'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  const Agreement a = AgreementOnUnseen(dir + "/keys", dir + "/ours/frames.csv", dir + "/dlib/frames.csv");
  MESSAGE("person-specific dlib model vs the pretrained one on " << a.frames << " frames not in training: mean NME " << a.mean
                                                                  << ", max " << a.worst);
  CHECK(a.mean < 0.03);
  CHECK(a.worst < 0.08);
}

TEST_CASE("train refuses bad input with one line and its exit code") {
  const std::string dir = hemiface::testing::FreshDir("cli_train_bad");
  ExpectOneLineError("train --images '" + dir + "' --out '" + dir + "/m.aam'", 2, "missing --tracker");
  ExpectOneLineError("train --tracker replay --images '" + dir + "' --out '" + dir + "/m.aam'", 2,
                     "cannot train tracker 'replay'; trainable: aam, asm, dlib");
  ExpectOneLineError("train --tracker dlib --images '" + dir + "' --dlib-trees 0 --out '" + dir + "/m.dat'", 2,
                     "dlib training: trees_per_level must be in 1..5000, got 0");
  ExpectOneLineError("train --tracker dlib --images '" + dir + "' --dlib-box-jitter 0.5 --out '" + dir + "/m.dat'", 2,
                     "dlib training: box_jitter must be in [0, 0.2]");
  ExpectOneLineError("train --tracker dlib --images '" + dir + "' --asm-levels 2 --out '" + dir + "/m.dat'", 2,
                     "--asm-levels applies to tracker 'asm', not 'dlib'");
  ExpectOneLineError("train --tracker aam --images '" + dir + "' --dlib-trees 50 --out '" + dir + "/m.aam'", 2,
                     "--dlib-trees applies to tracker 'dlib', not 'aam'");
  ExpectOneLineError("train --tracker dlib --images '" + dir + "' --out '" + dir + "/m.dat'", 6, "0 annotated images");
  ExpectOneLineError("train --tracker aam --out '" + dir + "/m.aam'", 2, "missing --images");
  ExpectOneLineError("train --tracker aam --images '" + dir + "/absent' --out '" + dir + "/m.aam'", 3, "is not a folder");
  ExpectOneLineError("train --tracker aam --images '" + dir + "' --out '" + dir + "/m.aam'", 6, "0 annotated images");
  ExpectOneLineError("train --tracker aam --images '" + dir + "' --aam-levels 9 --out '" + dir + "/m.aam'", 2,
                     "levels must be in [1, 4]");
  ExpectOneLineError("train --tracker asm --images '" + dir + "' --asm-levels 0 --out '" + dir + "/m.asm'", 2,
                     "asm: levels must be in [1, 4]");
  ExpectOneLineError("train --tracker asm --images '" + dir + "' --aam-levels 2 --out '" + dir + "/m.asm'", 2,
                     "--aam-levels applies to tracker 'aam', not 'asm'");
  ExpectOneLineError("train --tracker aam --images '" + dir + "' --asm-profile 3 --out '" + dir + "/m.aam'", 2,
                     "--asm-profile applies to tracker 'asm', not 'aam'");
  // A .pts with a wrong point count names the file.
  std::filesystem::copy_file(hemiface::testing::GraceHopperPhoto(), dir + "/a.jpg");
  std::filesystem::copy_file(hemiface::testing::GraceHopperPhoto(), dir + "/b.jpg");
  {
    std::ofstream pts(dir + "/a.pts");
    pts << "1 2\n3 4\n";
  }
  ExpectOneLineError("train --tracker aam --images '" + dir + "' --out '" + dir + "/m.aam'", 6, "a.pts");
  ExpectOneLineError("train --tracker asm --images '" + dir + "' --out '" + dir + "/m.asm'", 6, "a.pts");
  ExpectOneLineError("train --tracker dlib --images '" + dir + "' --out '" + dir + "/m.dat'", 6, "a.pts");
  CHECK_FALSE(std::filesystem::exists(dir + "/m.aam"));
  CHECK_FALSE(std::filesystem::exists(dir + "/m.asm"));
  CHECK_FALSE(std::filesystem::exists(dir + "/m.dat"));
}
