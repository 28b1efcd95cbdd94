// Every bad input named in the foundation issue: one line on stderr, a distinct exit code.

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "tests/support/test_support.h"

using hemiface::testing::RunHemiface;

namespace {

constexpr int kUsage = 2, kInput = 3, kModel = 4, kOutput = 5, kData = 6;

void ExpectError(const std::string& args, int code, const std::string& text) {
  hemiface::testing::ExpectOneLineError(args, code, text);
}

std::string Demo() { return "'" + hemiface::testing::DemoVideo() + "'"; }

}  // namespace

TEST_CASE("missing input, a directory without images, a zero-byte file, a text file") {
  const std::string dir = hemiface::testing::FreshDir("bad_inputs");
  ExpectError("measure '" + dir + "/absent.mp4' --out '" + dir + "/o1'", kInput, "does not exist");
  std::filesystem::create_directories(dir + "/empty_dir");
  ExpectError("measure '" + dir + "/empty_dir' --out '" + dir + "/o2'", kInput, "holds no images");
  std::ofstream(dir + "/zero.mp4").flush();
  ExpectError("measure '" + dir + "/zero.mp4' --out '" + dir + "/o3'", kInput, "is an empty file");
  std::ofstream(dir + "/text.mp4") << "hello, not a video\n";
  ExpectError("measure '" + dir + "/text.mp4' --out '" + dir + "/o4'", kInput, "cannot decode");
  CHECK_FALSE(std::filesystem::exists(dir + "/o4"));  // nothing is written for a failed start
}

TEST_CASE("unknown tracker, measure, option and command list the valid choices") {
  const std::string out = hemiface::testing::FreshDir("bad_usage");
  ExpectError("measure " + Demo() + " --tracker aan --out '" + out + "'", kUsage, "unknown tracker 'aan'; known: aam, asm, dlib, replay");
  ExpectError("measure " + Demo() + " --measure procrustse --out '" + out + "'", kUsage,
              "unknown measure 'procrustse'; known: movement, procrustes, texture");
  ExpectError("measure " + Demo() + " --trakcer dlib --out '" + out + "'", kUsage, "did you mean '--tracker'?");
  ExpectError("measure " + Demo() + " --track dlib --out '" + out + "'", kUsage, "unknown option");  // no abbreviations
  ExpectError("mesure " + Demo(), kUsage, "unknown command 'mesure'; known: annotate, batch, compare, eval, list, measure");
  ExpectError("measure " + Demo(), kUsage, "missing --out");
  ExpectError("measure --out '" + out + "'", kUsage, "missing INPUT");
  ExpectError("measure " + Demo() + " --verify-interval x --out '" + out + "'", kUsage, "verify-interval");
  ExpectError("measure " + Demo() + " --dlib-box-samples 3 --out '" + out + "'", kUsage, "dlib: box_samples must be 1, 5 or 7, got 3");
  ExpectError("measure " + Demo() + " --tracker replay --landmarks x.csv --dlib-box-samples 5 --out '" + out + "'", kUsage,
              "--dlib-box-samples applies to tracker 'dlib', not 'replay'");
  ExpectError("measure " + Demo() + " --tracker replay --landmarks x.csv --dlib-mirror --out '" + out + "'", kUsage,
              "--dlib-mirror applies to tracker 'dlib', not 'replay'");
  ExpectError("measure " + Demo() + " --face biggest --out '" + out + "'", kUsage, "face must be one of");
  ExpectError("measure " + Demo() + " --procrustes-regions mouht --out '" + out + "'", kUsage, "unknown region 'mouht'");
  ExpectError("measure " + Demo() + " --procrustes-weight mouth --out '" + out + "'", kUsage, "expected REGION=NUMBER");
}

TEST_CASE("options that do nothing for the input at hand are refused with one line, before anything is written") {
  const std::string dir = hemiface::testing::FreshDir("bad_input_kind");
  const std::string out = dir + "/out", photos = dir + "/photos", demo = hemiface::testing::DemoVideo();
  std::filesystem::create_directories(photos);
  std::filesystem::copy_file(hemiface::testing::GraceHopperPhoto(), photos + "/one.jpg");
  std::ofstream(dir + "/landmarks.csv") << "frame\n";
  const std::string to = " --out '" + out + "'";
  // A video file: the image folder's options.
  ExpectError("measure " + Demo() + " --stills" + to, kUsage,
              "--stills does nothing for INPUT '" + demo + "' (a video file); it applies to an image folder");
  ExpectError("measure " + Demo() + " --fps 30" + to, kUsage,
              "--fps does nothing for INPUT '" + demo + "' (a video file); it applies to an image sequence (an image folder "
              "without --stills)");
  ExpectError("measure " + Demo() + " --tracker replay --landmarks x.csv --fps 25" + to, kUsage, "--fps does nothing for INPUT");
  // Stills: no timestamps, and no face tracked from one photo to the next.
  ExpectError("measure '" + photos + "' --stills --fps 30" + to, kUsage,
              "--fps does nothing for INPUT '" + photos + "' (an image folder of --stills); it applies to an image sequence");
  ExpectError("measure '" + photos + "' --stills --verify-interval 5" + to, kUsage,
              "--verify-interval does nothing for INPUT '" + photos + "' (an image folder of --stills); it applies to a video "
              "or an image sequence (a face tracked from frame to frame)");
  ExpectError("measure '" + photos + "' --stills --detect-every-frame" + to, kUsage, "--detect-every-frame does nothing for INPUT");
  ExpectError("measure '" + photos + "' --stills -m movement --neutral-window 2" + to, kUsage,
              "--neutral-window does nothing for INPUT '" + photos + "' (an image folder of --stills); it applies to a video, an "
              "image sequence or landmarks (frames with timestamps)");
  // Landmarks replayed as INPUT: their own timestamps, one sequence.
  ExpectError("measure '" + dir + "/landmarks.csv' --tracker replay --stills" + to, kUsage,
              "--stills does nothing for INPUT '" + dir + "/landmarks.csv' (landmarks, with their own timestamps)");
  ExpectError("measure '" + dir + "/landmarks.csv' --tracker replay --fps 30" + to, kUsage, "--fps does nothing for INPUT");
  CHECK_FALSE(std::filesystem::exists(out));
  // compare and batch refuse them too (batch before any row runs).
  ExpectError("compare " + Demo() + " --trackers dlib,replay --landmarks x.csv --stills" + to, kUsage,
              "--stills does nothing for INPUT '" + demo + "' (a video file)");
  std::ofstream(dir + "/m.csv") << "subject,session,condition,video,fps\ns1,a,base," << demo << ",30\n";
  ExpectError("batch '" + dir + "/m.csv'" + to, kUsage,
              "manifest '" + dir + "/m.csv' line 2: --fps does nothing for INPUT '" + demo + "' (a video file)");
  CHECK_FALSE(std::filesystem::exists(out + "/s1"));
  // Where they do something, they are taken.
  const auto sequence = RunHemiface("measure '" + photos + "' --fps 30 --pose-correction none --quiet --no-report" + to);
  INFO(sequence.output);
  CHECK(sequence.exit_code == 0);
}

TEST_CASE("options of another tracker conflict") {
  const std::string out = hemiface::testing::FreshDir("bad_conflict");
  ExpectError("measure " + Demo() + " --tracker replay --landmarks x.csv --model m.dat --out '" + out + "'", kUsage,
              "--model applies to tracker 'dlib', 'aam' or 'asm', not 'replay'");
  ExpectError("measure " + Demo() + " --landmarks x.csv --out '" + out + "'", kUsage, "--landmarks applies to tracker 'replay'");
  ExpectError("measure " + Demo() + " --aam-fitter regression --out '" + out + "'", kUsage,
              "--aam-fitter applies to tracker 'aam', not 'dlib'");
  ExpectError("measure " + Demo() + " --tracker aam --out '" + out + "'", kUsage, "aam: --model is required");
  ExpectError("measure " + Demo() + " --tracker aam --model m.aam --aam-fitter newton --out '" + out + "'", kUsage,
              "fitter must be project-out, alternating or regression");
}

TEST_CASE("a missing, corrupt or foreign AAM or ASM model is a model error") {
  const std::string dir = hemiface::testing::FreshDir("bad_aam_model");
  const std::string out = dir + "/out";
  {
    std::ofstream garbage(dir + "/garbage.model");
    garbage << "this is not a model";
  }
  for (const std::string kind : {"aam", "asm"}) {
    CAPTURE(kind);
    const std::string upper = kind == "aam" ? "AAM" : "ASM";
    ExpectError("measure " + Demo() + " --tracker " + kind + " --model '" + dir + "/none." + kind + "' --out '" + out + "'",
                kModel, upper + " model '" + dir + "/none." + kind + "' does not exist");
    ExpectError("measure " + Demo() + " --tracker " + kind + " --model '" + dir + "/garbage.model' --out '" + out + "'", kModel,
                "not a hemiface " + upper + " model (bad magic)");
    // The dlib predictor is a model file too, but not one of these.
    ExpectError("measure " + Demo() + " --tracker " + kind +
                    " --model /usr/share/dlib/shape_predictor_68_face_landmarks.dat --out '" + out + "'",
                kModel, "bad magic");
    ExpectError("measure " + Demo() + " --tracker " + kind + " --out '" + out + "'", kUsage, kind + ": --model is required");
  }
  ExpectError("measure " + Demo() + " --tracker asm --model m.asm --asm-search 0 --out '" + out + "'", kUsage,
              "asm: search_half_length must be in [1, 20]");
  ExpectError("measure " + Demo() + " --tracker aam --model m.aam --asm-iterations 3 --out '" + out + "'", kUsage,
              "--asm-iterations applies to tracker 'asm', not 'aam'");
  CHECK_FALSE(std::filesystem::exists(out + "/frames.csv"));
}

TEST_CASE("measure options without their measure, conflicting neutral choices, a neutral past the end") {
  const std::string out = hemiface::testing::FreshDir("bad_measure_options");
  ExpectError("measure " + Demo() + " --neutral-frame 3 --out '" + out + "'", kUsage,
              "--neutral-frame applies to measure 'movement', which is not selected");
  ExpectError("measure " + Demo() + " --texture-no-equalise --out '" + out + "'", kUsage, "applies to measure 'texture'");
  ExpectError("measure " + Demo() + " -m movement --neutral-frame 3 --neutral-time 1 --out '" + out + "'", kUsage,
              "at most one of --neutral-frame, --neutral-time, --neutral-landmarks");
  ExpectError("measure " + Demo() + " -m movement --neutral-frame 100000 --out '" + out + "'", kUsage,
              "neutral frame 100000 is past the end");
  ExpectError("measure " + Demo() + " -m movement --neutral-landmarks '" + out + "/absent.pts' --out '" + out + "'", kInput,
              "cannot read landmark file");
  ExpectError("measure " + Demo() + " -m texture --texture-pixels-per-iod 2 --out '" + out + "'", kUsage, "pixels_per_iod");
}

TEST_CASE("an unwritable output folder and existing results are output errors") {
  const std::string dir = hemiface::testing::FreshDir("bad_output");
  std::ofstream(dir + "/a_file") << "x";
  // Root may write anywhere, so the folder is made impossible: its parent is a file.
  ExpectError("measure " + Demo() + " --out '" + dir + "/a_file/out'", kOutput, "cannot create output folder");
  std::filesystem::create_directories(dir + "/done");
  std::ofstream(dir + "/done/frames.csv") << "frame\n";
  ExpectError("measure " + Demo() + " --out '" + dir + "/done'", kOutput, "pass --overwrite");
}

TEST_CASE("model problems: missing and corrupt model files") {
  const std::string dir = hemiface::testing::FreshDir("bad_model");
  ExpectError("measure " + Demo() + " --model '" + dir + "/absent.dat' --out '" + dir + "/o'", kModel, "does not exist");
  std::ofstream(dir + "/corrupt.dat") << "garbage";
  ExpectError("measure " + Demo() + " --model '" + dir + "/corrupt.dat' --out '" + dir + "/o'", kModel,
              "is not a dlib shape predictor");
}

TEST_CASE("replay CSV with wrong columns, bad rows, or a bad scheme") {
  const std::string dir = hemiface::testing::FreshDir("bad_replay");
  ExpectError("measure " + Demo() + " --tracker replay --out '" + dir + "/o0'", kUsage, "give the landmarks with --landmarks");
  std::ofstream(dir + "/cols.csv") << "frame,timestamp,success,x_0,y_0\n0,0,1,1,1\n";
  ExpectError("measure '" + dir + "/cols.csv' --tracker replay --out '" + dir + "/o1'", kData,
              "has 1 landmark columns x_0.. but the scheme has 68 points");
  std::ofstream(dir + "/nosuccess.csv") << "frame,timestamp,x_0\n0,0,1\n";
  ExpectError("measure '" + dir + "/nosuccess.csv' --tracker replay --out '" + dir + "/o2'", kData, "lacks column 'success'");
  std::ofstream(dir + "/scheme.json") << "{}";
  ExpectError("measure '" + dir + "/cols.csv' --tracker replay --scheme '" + dir + "/scheme.json' --out '" + dir + "/o3'",
              kData, "lacks \"format\"");
  std::ofstream(dir + "/time.csv") << "frame,timestamp,success\n0,abc,1\n";
  ExpectError("measure '" + dir + "/time.csv' --tracker replay --out '" + dir + "/o4'", kData, "timestamp is not a number");
}
