// Integration: the person-specific workflow on the demo video (select-frames --annotate dlib,
// train --tracker aam|asm|dlib, measure --tracker aam|asm|dlib --model), and train's bad inputs.

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "framework/io/pts_io.h"
#include "framework/training/annotation_folder.h"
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
// that were not keyframes (selection.json of `keys`) and that the tracker succeeded on.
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
    if (keyframe[f] || ours[f].rows() == 0) continue;  // a frame the tracker failed on (the callers count them)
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

// The demo video's 10 keyframes annotated by dlib, selected once for the test cases below.
const std::string& DemoKeys() {
  static const std::string keys = [] {
    const std::string dir = hemiface::testing::FreshDir("cli_train_keys");
    const auto r = RunHemiface("select-frames " + Demo() + " --count 10 --annotate dlib --out '" + dir + "/keys'");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    return dir + "/keys";
  }();
  return keys;
}

// The pretrained dlib tracker's frames.csv over the demo video, measured once.
const std::string& PretrainedDlibOnDemo() {
  static const std::string frames = [] {
    const std::string dir = hemiface::testing::FreshDir("cli_train_pretrained");
    const auto r = RunHemiface("measure " + Demo() + " -q --no-report --out '" + dir + "'");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    return dir + "/frames.csv";
  }();
  return frames;
}

// `train --tracker TRACKER` on DemoKeys(), writing MODEL; it must succeed and say so.
void TrainOnDemoKeys(const std::string& tracker, const std::string& model) {
  const auto r = RunHemiface("train --tracker " + tracker + " --images '" + DemoKeys() + "' --out '" + model + "'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  CHECK(r.output.find("trained " + tracker + " on") != std::string::npos);
}

}  // namespace

TEST_CASE("a person-specific AAM from 10 dlib-annotated keyframes tracks every frame of the demo video") {
  const std::string dir = hemiface::testing::FreshDir("cli_train_aam");
  TrainOnDemoKeys("aam", dir + "/face.aam");
  const nlohmann::json trained = ReadJson(dir + "/face.aam.json");
  CHECK(trained["images"]["annotated"].get<int>() >= 8);
  CHECK(trained["box_relation"]["faces"].get<int>() >= 8);  // the detector found the face in the keyframes
  CHECK(trained["model"]["levels"].size() == 3);

  for (const std::string fitter : {"project-out", "regression"}) {
    CAPTURE(fitter);
    const std::string out = dir + "/aam_" + fitter;
    const auto r = RunHemiface("measure " + Demo() + " --tracker aam --model '" + dir + "/face.aam' --aam-fitter " + fitter +
                    " --measure all -q --out '" + out + "'");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    CheckAllMeasured(out);
    const nlohmann::json summary = ReadJson(out + "/summary.json");
    CHECK(summary["tracker"]["settings"]["fitter"] == fitter);
    CHECK(summary["tracker"]["settings"]["model_sha256"] == trained["model"]["sha256"]);
  }

  // Landmarks against the dlib tracker on the same video: the frames the model was not
  // trained on agree as well as those it was.
  for (const std::string fitter : {"project-out", "regression"}) {
    CAPTURE(fitter);
    const Agreement a = AgreementOnUnseen(DemoKeys(), dir + "/aam_" + fitter + "/frames.csv", PretrainedDlibOnDemo());
    MESSAGE("AAM (" << fitter << ") vs dlib on " << a.frames << " frames not in training: mean NME " << a.mean << ", max "
                    << a.worst);
    CHECK(a.mean < 0.03);
    CHECK(a.worst < 0.08);
  }

  // --init dlib: every frame fitted from the dlib tracker's landmarks.
  const auto r = RunHemiface("measure " + Demo() + " --tracker aam --model '" + dir + "/face.aam' --init dlib -q --no-report --out '" +
                             dir + "/aam_init_dlib'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  const nlohmann::json settings = ReadJson(dir + "/aam_init_dlib/summary.json")["tracker"]["settings"];
  CHECK(settings["init"] == "dlib");
  CHECK(settings["init_tracker"]["model_path"] == "/usr/share/dlib/shape_predictor_68_face_landmarks.dat");
  CHECK(settings["run_counts"]["starts_from_dlib"] == 250);
  const Agreement from_dlib = AgreementOnUnseen(DemoKeys(), dir + "/aam_init_dlib/frames.csv", PretrainedDlibOnDemo());
  MESSAGE("AAM from dlib's landmarks vs dlib: mean NME " << from_dlib.mean << ", max " << from_dlib.worst);
  CHECK(from_dlib.mean > 0);  // refined, not dlib's landmarks passed through
  CHECK(from_dlib.mean < 0.03);
}

TEST_CASE("an AAM of gradient orientations (--aam-features igo) from the keyframes tracks every frame of the demo video") {
  const std::string dir = hemiface::testing::FreshDir("cli_train_aam_igo");
  const auto trained_run =
      RunHemiface("train --tracker aam --aam-features igo --images '" + DemoKeys() + "' --out '" + dir + "/face.aam'");
  REQUIRE_MESSAGE(trained_run.exit_code == 0, trained_run.output);
  const nlohmann::json trained = ReadJson(dir + "/face.aam.json");
  CHECK(trained["model"]["features"] == "igo");
  CHECK(trained["model"]["levels"][0]["texture_values"] == 2 * trained["model"]["levels"][0]["texture_pixels"].get<int>());
  for (const std::string fitter : {"project-out", "regression"}) {
    CAPTURE(fitter);
    const std::string out = dir + "/aam_" + fitter;
    const auto r = RunHemiface("measure " + Demo() + " --tracker aam --model '" + dir + "/face.aam' --aam-fitter " + fitter +
                               " -q --no-report --out '" + out + "'");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    const nlohmann::json summary = ReadJson(out + "/summary.json");
    CHECK(summary["frames"]["success"] == 250);
    CHECK(summary["tracker"]["settings"]["model"]["features"] == "igo");
    const Agreement a = AgreementOnUnseen(DemoKeys(), out + "/frames.csv", PretrainedDlibOnDemo());
    MESSAGE("AAM (igo, " << fitter << ") vs dlib on " << a.frames << " frames not in training: mean NME " << a.mean << ", max "
                         << a.worst);
    CHECK(a.frames >= 240);
    CHECK(a.mean < 0.03);
    CHECK(a.worst < 0.08);
  }
  ExpectOneLineError("train --tracker aam --aam-features hog --images '" + DemoKeys() + "' --out '" + dir + "/bad.aam'", 2,
                     "aam: --aam-features must be grey or igo, not 'hog'");
  ExpectOneLineError("train --tracker asm --aam-features igo --images '" + DemoKeys() + "' --out '" + dir + "/bad.asm'", 2,
                     "--aam-features applies to tracker 'aam', not 'asm'");
}

TEST_CASE("a person-specific ASM from 10 dlib-annotated keyframes tracks every frame of the demo video") {
  const std::string dir = hemiface::testing::FreshDir("cli_train_asm");
  TrainOnDemoKeys("asm", dir + "/face.asm");
  const nlohmann::json trained = ReadJson(dir + "/face.asm.json");
  CHECK(trained["tracker"] == "asm");
  CHECK(trained["model"]["levels"].size() == 3);
  CHECK(trained["model"]["profile_length"] == 17);
  CHECK(trained["box_relation"]["faces"].get<int>() >= 8);

  const auto r = RunHemiface("measure " + Demo() + " --tracker asm --model '" + dir + "/face.asm' --measure all -q --out '" + dir + "/asm'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  CheckAllMeasured(dir + "/asm");
  const nlohmann::json summary = ReadJson(dir + "/asm/summary.json");
  CHECK(summary["tracker"]["name"] == "asm");
  CHECK(summary["tracker"]["settings"]["model_sha256"] == trained["model"]["sha256"]);
  CHECK(summary["tracker"]["settings"]["run_counts"]["full_frame_detections"] == 1);

  const Agreement a = AgreementOnUnseen(DemoKeys(), dir + "/asm/frames.csv", PretrainedDlibOnDemo());
  MESSAGE("ASM vs dlib on " << a.frames << " frames not in training: mean NME " << a.mean << ", max " << a.worst);
  CHECK(a.mean < 0.04);
  CHECK(a.worst < 0.1);

  // --init dlib, and its errors.
  const auto from = RunHemiface("measure " + Demo() + " --tracker asm --model '" + dir + "/face.asm' --init dlib -q --no-report --out '" +
                                dir + "/asm_init_dlib'");
  REQUIRE_MESSAGE(from.exit_code == 0, from.output);
  CHECK(ReadJson(dir + "/asm_init_dlib/summary.json")["tracker"]["settings"]["run_counts"]["starts_from_dlib"] == 250);
  const Agreement from_dlib = AgreementOnUnseen(DemoKeys(), dir + "/asm_init_dlib/frames.csv", PretrainedDlibOnDemo());
  MESSAGE("ASM from dlib's landmarks vs dlib: mean NME " << from_dlib.mean << ", max " << from_dlib.worst);
  CHECK(from_dlib.mean > 0);
  CHECK(from_dlib.mean < 0.04);
  ExpectOneLineError("measure " + Demo() + " --tracker asm --model '" + dir + "/face.asm' --init head --out '" + dir + "/x'", 2,
                     "asm: --init must be box or dlib, not 'head'");
  ExpectOneLineError("measure " + Demo() + " --init dlib --out '" + dir + "/x'", 2, "--init applies to tracker 'aam' or 'asm', not 'dlib'");
}

TEST_CASE("an ASM with the learnt search (--asm-fitter regression), trained on the keyframes and their mirrors, tracks the demo") {
  const std::string dir = hemiface::testing::FreshDir("cli_train_asm_regression");
  const auto trained_run = RunHemiface("train --tracker asm --asm-fitter regression --asm-stages 3 --augment mirror --images '" +
                                       DemoKeys() + "' --out '" + dir + "/face.asm'");
  REQUIRE_MESSAGE(trained_run.exit_code == 0, trained_run.output);
  const nlohmann::json trained = ReadJson(dir + "/face.asm.json");
  // Every keyframe dlib annotated, and its mirror; 4 starts around the box and 2 near the truth each.
  const int photos = trained["images"]["annotated"].get<int>();
  CHECK(photos >= 8);
  CHECK(trained["augmentation"]["mirrors"] == photos);
  CHECK(trained_run.output.find("asm: regression stage 3 of 3: " + std::to_string(2 * photos * 6) + " samples") != std::string::npos);
  CHECK(trained["model"]["fitter"] == "regression");
  CHECK(trained["model"]["regression"]["stages"] == 3);
  CHECK(trained["model"]["regression"]["training_samples"] == 2 * photos * 6);
  CHECK(trained["model"]["regression"]["detected_faces"].get<int>() >= 2 * photos - 2);

  const auto r = RunHemiface("measure " + Demo() + " --tracker asm --model '" + dir + "/face.asm' -q --no-report --out '" + dir + "/asm'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  const nlohmann::json summary = ReadJson(dir + "/asm/summary.json");
  CHECK(summary["frames"]["success"] == 250);
  CHECK(summary["tracker"]["settings"]["distance_reference"].get<double>() >
        summary["tracker"]["settings"]["model"]["training_distance_p95"].get<double>());
  CHECK(summary["tracker"]["settings"]["fitter"]["kind"] == "regression");
  CHECK(summary["tracker"]["settings"]["fitter"]["stages"] == 3);
  const Agreement a = AgreementOnUnseen(DemoKeys(), dir + "/asm/frames.csv", PretrainedDlibOnDemo());
  MESSAGE("ASM (learnt search) vs dlib on " << a.frames << " frames not in training: mean NME " << a.mean << ", max " << a.worst);
  CHECK(a.frames >= 240);
  CHECK(a.mean < 0.03);
  CHECK(a.worst < 0.06);

  const std::string out = " --images '" + DemoKeys() + "' --out '" + dir + "/bad.asm'";
  ExpectOneLineError("train --tracker asm --asm-stages 3" + out, 2, "--asm-stages applies to --asm-fitter regression");
  ExpectOneLineError("train --tracker asm --asm-fitter bogus" + out, 2, "asm: --asm-fitter must be profiles or regression, not 'bogus'");
  ExpectOneLineError("train --tracker asm --asm-fitter regression --asm-lambda 0" + out, 2, "asm: regression lambda must be > 0");
  ExpectOneLineError("train --tracker aam --asm-fitter regression" + out, 2, "--asm-fitter applies to tracker 'asm', not 'aam'");
  CHECK_FALSE(std::filesystem::exists(dir + "/bad.asm"));
}

TEST_CASE("a person-specific dlib shape predictor from 10 dlib-annotated keyframes tracks every frame of the demo video") {
  const std::string dir = hemiface::testing::FreshDir("cli_train_dlib");
  TrainOnDemoKeys("dlib", dir + "/face.dat");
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
  TrainOnDemoKeys("dlib", dir + "/again.dat");
  CHECK(ReadJson(dir + "/again.dat.json")["model"]["sha256"] == trained["model"]["sha256"]);

  const auto r = RunHemiface("measure " + Demo() + " --model '" + dir + "/face.dat' --measure all -q --out '" + dir + "/ours'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  CheckAllMeasured(dir + "/ours");
  const nlohmann::json summary = ReadJson(dir + "/ours/summary.json");
  CHECK(summary["tracker"]["name"] == "dlib");
  CHECK(summary["tracker"]["settings"]["model_sha256"] == trained["model"]["sha256"]);

  const Agreement a = AgreementOnUnseen(DemoKeys(), dir + "/ours/frames.csv", PretrainedDlibOnDemo());
  MESSAGE("person-specific dlib model vs the pretrained one on " << a.frames << " frames not in training: mean NME " << a.mean
                                                                  << ", max " << a.worst);
  CHECK(a.mean < 0.03);
  CHECK(a.worst < 0.08);
}

TEST_CASE("train refuses bad input with one line and its exit code") {
  const std::string dir = hemiface::testing::FreshDir("cli_train_bad");
  // `train --tracker TRACKER --images DIR EXTRA --out DIR/m.TRACKER`
  auto train = [&](const std::string& tracker, const std::string& extra) {
    return "train --tracker " + tracker + " --images '" + dir + "' " + extra + " --out '" + dir + "/m." + tracker + "'";
  };
  ExpectOneLineError("train --images '" + dir + "' --out '" + dir + "/m.aam'", 2, "missing --tracker");
  ExpectOneLineError("train --tracker aam --out '" + dir + "/m.aam'", 2, "missing --images");
  ExpectOneLineError("train --tracker aam --images '" + dir + "/absent' --out '" + dir + "/m.aam'", 3, "is not a folder");
  const struct {
    const char *tracker, *extra;
    int code;
    const char* text;
  } cases[] = {
      {"replay", "", 2, "cannot train tracker 'replay'; trainable: aam, asm, dlib"},
      {"aam", "", 6, "0 annotated images"},
      {"dlib", "", 6, "0 annotated images"},
      {"aam", "--aam-levels 9", 2, "levels must be in [1, 4]"},
      {"asm", "--asm-levels 0", 2, "asm: levels must be in [1, 4]"},
      {"dlib", "--dlib-trees 0", 2, "dlib training: trees_per_level must be in 1..5000, got 0"},
      {"dlib", "--dlib-box-jitter 0.5", 2, "dlib training: box_jitter must be in [0, 0.2]"},
      {"asm", "--aam-levels 2", 2, "--aam-levels applies to tracker 'aam', not 'asm'"},
      {"aam", "--asm-profile 3", 2, "--asm-profile applies to tracker 'asm', not 'aam'"},
      {"dlib", "--asm-levels 2", 2, "--asm-levels applies to tracker 'asm', not 'dlib'"},
      {"aam", "--dlib-trees 50", 2, "--dlib-trees applies to tracker 'dlib', not 'aam'"},
  };
  for (const auto& c : cases) ExpectOneLineError(train(c.tracker, c.extra), c.code, c.text);
  // A model that cannot be written (its folder is absent): exit 5, nothing created.
  for (const std::string tracker : {"aam", "dlib"}) {
    const std::string fast = tracker == "dlib" ? " --dlib-trees 5" : "";
    ExpectOneLineError("train --tracker " + tracker + " --images '" + DemoKeys() + "'" + fast + " --out '" + dir + "/absent/m." +
                           tracker + "'",
                       5, "cannot write");
    CHECK_FALSE(std::filesystem::exists(dir + "/absent"));
  }
  // A .pts with a wrong point count names the file.
  std::filesystem::copy_file(hemiface::testing::GraceHopperPhoto(), dir + "/a.jpg");
  std::filesystem::copy_file(hemiface::testing::GraceHopperPhoto(), dir + "/b.jpg");
  {
    std::ofstream pts(dir + "/a.pts");
    pts << "1 2\n3 4\n";
  }
  for (const std::string tracker : {"aam", "asm", "dlib"}) {
    ExpectOneLineError(train(tracker, ""), 6, "a.pts");
    CHECK_FALSE(std::filesystem::exists(dir + "/m." + tracker));
  }
}

TEST_CASE("train reports how many of its images were reviewed and corrected in hemiface annotate") {
  const std::string dir = hemiface::testing::FreshDir("cli_train_reviewed");
  const hemiface::Points face = hemiface::testing::RealFace68();
  for (const char* stem : {"a", "b", "c"}) {
    std::filesystem::copy_file(hemiface::testing::GraceHopperPhoto(), dir + "/" + stem + ".jpg");
    hemiface::WritePts(dir + "/" + stem + ".pts", face);
  }
  {
    // a corrected (point 48 moved), b reviewed and left as it was, c not reviewed.
    hemiface::AnnotationFolder folder(dir);
    hemiface::Points moved = face;
    moved(48, 0) += 3;
    folder.Save("a.jpg", hemiface::PtsText(moved));
    folder.Save("b.jpg", hemiface::PtsText(face));
  }
  const auto r = RunHemiface("train --tracker dlib --dlib-trees 5 --images '" + dir + "' --out '" + dir + "/face.dat'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  CHECK(r.output.find("reviewed in 'hemiface annotate': 2 of 3 images, 1 corrected (points moved)") != std::string::npos);
  const nlohmann::json trained = ReadJson(dir + "/face.dat.json");
  CHECK(trained["images"]["reviewed"] == 2);
  CHECK(trained["images"]["corrected"] == 1);
  // A broken record is an error, not silently no review.
  std::ofstream(dir + "/annotations.json") << "{\"format\": \"hemiface-annotations\"";
  ExpectOneLineError("train --tracker dlib --dlib-trees 5 --images '" + dir + "' --out '" + dir + "/face2.dat'", 6,
                     "annotations.json' is not a valid annotations record");
}

TEST_CASE("train --augment: bad values are one-line errors with exit 2 (a missing --face3d folder 3)") {
  const std::string dir = hemiface::testing::FreshDir("cli_train_augment_bad");
  auto train = [&](const std::string& extra) {
    return "train --tracker dlib --dlib-trees 5 " + extra + " --images '" + DemoKeys() + "' --out '" + dir + "/m.dat'";
  };
  const struct {
    const char* extra;
    int code;
    const char* text;
  } cases[] = {
      {"--augment bogus", 2, "unknown --augment 'bogus'; known: none, mirror, asymmetric"},
      {"--augment-count 3", 2, "--augment-count applies to --augment asymmetric"},
      {"--augment mirror --face3d /tmp", 2, "--face3d applies to --augment asymmetric"},
      {"--augment asymmetric --augment-count -1", 2, "deformations must be in 0..100, got -1"},
      {"--augment asymmetric --augment-count 101", 2, "deformations must be in 0..100, got 101"},
      {"--augment asymmetric --augment-min-weight 0", 2, "0 < min_weight <= max_weight <= 3"},
      {"--augment asymmetric --augment-max-weight 3.5", 2, "0 < min_weight <= max_weight <= 3"},
      {"--augment asymmetric --augment-max-shapes 0", 2, "max_shapes must be in 1..5"},
      {"--augment asymmetric --augment-shapes jawOpen", 2, "shape 'jawOpen' is not one-sided"},
      {"--augment asymmetric --augment-shapes mouthSmile_L,noSuchShape_R", 2, "the face mesh has no blendshape 'noSuchShape_R'"},
      {"--augment asymmetric", 2, "the face mesh has no blendshape 'mouthDimple_L' (a face3d folder adds 57); pass --face3d DIR"},
      {"--augment asymmetric --face3d /absent/face3d", 3, "--face3d '/absent/face3d' is not a folder"},
  };
  for (const auto& c : cases) {
    ExpectOneLineError(train(c.extra), c.code, c.text);
    CHECK_FALSE(std::filesystem::exists(dir + "/m.dat"));
  }
  ExpectOneLineError("train --tracker aam --augment asymmetric --images '" + DemoKeys() + "' --out '" + dir + "/m.aam'", 2,
                     "--augment asymmetric applies to tracker 'dlib', not 'aam' (mirror applies to all)");
}

TEST_CASE("train --augment asymmetric: every image, its mirror and its deformations train the model, reproducibly") {
  const std::string dir = hemiface::testing::FreshDir("cli_train_augment");
  // The built-in mesh's one-sided shapes: no face3d folder needed.
  auto train = [&](const std::string& extra, const std::string& model) {
    const auto r = RunHemiface("train --tracker dlib --dlib-trees 5 --images '" + DemoKeys() + "' " + extra + " --out '" + dir + "/" +
                               model + "'");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    return ReadJson(dir + "/" + model + ".json");
  };
  const std::string asymmetric = "--augment asymmetric --augment-count 2 --augment-shapes mouthSmile_L,mouthSmile_R,eyeBlink_L,eyeBlink_R";
  const nlohmann::json a = train(asymmetric, "a.dat");
  const int images = a["images"]["annotated"].get<int>();
  const nlohmann::json& augmentation = a["augmentation"];
  MESSAGE("augmentation: " << augmentation.dump());
  CHECK(augmentation["mode"] == "asymmetric");
  CHECK(augmentation["mirrors"] == images);
  CHECK(augmentation["unfitted_photos"] == 0);
  CHECK(augmentation["deformations"].get<int>() + augmentation["deformations_outside_image"].get<int>() == 2 * images);
  CHECK(augmentation["deformations"].get<int>() >= images);
  const int training = augmentation["training_images"].get<int>();
  CHECK(training == 2 * images + augmentation["deformations"].get<int>());
  CHECK(a["model"]["samples"] == 10 * training);
  CHECK(augmentation["shapes"].size() == 4);

  CHECK(train(asymmetric, "again.dat")["model"]["sha256"] == a["model"]["sha256"]);
  CHECK(train(asymmetric + " --augment-seed 2", "seed2.dat")["model"]["sha256"] != a["model"]["sha256"]);
  const nlohmann::json mirror = train("--augment mirror", "mirror.dat");
  CHECK(mirror["augmentation"]["mirrors"] == images);
  CHECK(mirror["augmentation"]["deformations"] == 0);
  CHECK(mirror["model"]["samples"] == 10 * 2 * images);
  const nlohmann::json none = train("", "none.dat");
  CHECK(none["augmentation"]["mode"] == "none");
  CHECK(none["model"]["samples"] == 10 * images);
}
