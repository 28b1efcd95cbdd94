// Integration: `hemiface compare` on the demo video (the generated video of the packaged
// photo): dlib against the replay of dlib's own output agrees perfectly, each tracker's
// folder is what `measure` writes, and bad requests fail with one line.

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/support/test_support.h"

using hemiface::testing::ExpectOneLineError;
using hemiface::testing::RunHemiface;

namespace {

std::string Demo() { return "'" + hemiface::testing::DemoVideo() + "'"; }

nlohmann::json ReadJson(const std::string& path) { return hemiface::testing::ReadJsonFile(path); }

std::string ReadFile(const std::string& path) { return hemiface::testing::ReadTextFile(path); }

}  // namespace

TEST_CASE("compare: dlib against the replay of its own landmarks agrees perfectly") {
  const std::string dir = hemiface::testing::FreshDir("cli_compare");
  auto r = RunHemiface("measure " + Demo() + " -m all -q --out '" + dir + "/measured'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  r = RunHemiface("compare " + Demo() + " --trackers dlib,replay --landmarks '" + dir + "/measured/frames.csv' -m all -q --out '" +
                  dir + "/cmp'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  CHECK(r.output.find("dlib vs replay: 250 frames both tracked, landmark NME 0") != std::string::npos);

  // Each tracker's folder holds what measure writes; dlib's frames are measure's, byte for byte.
  CHECK(ReadFile(dir + "/cmp/dlib/frames.csv") == ReadFile(dir + "/measured/frames.csv"));
  const nlohmann::json dlib_summary = ReadJson(dir + "/cmp/dlib/summary.json");
  CHECK(dlib_summary["command"] == "compare");
  CHECK(dlib_summary["status"] == "complete");
  CHECK(dlib_summary["frames"]["success"] == 250);
  CHECK(ReadJson(dir + "/cmp/replay/summary.json")["frames"]["success"] == 250);

  const nlohmann::json a = ReadJson(dir + "/cmp/agreement.json");
  CHECK(a["status"] == "complete");
  CHECK(a["input"]["frames"] == 250);
  // One neutral frame, chosen with the first tracker, the same as measure chose.
  CHECK(a["neutral"]["chosen_with"] == "dlib");
  REQUIRE(dlib_summary["measures"][0]["name"] == "movement");
  CHECK(a["neutral"]["frame"] == dlib_summary["measures"][0]["settings"]["neutral"]["frame"]);
  CHECK(a["trackers"]["dlib"]["fps"].get<double>() > 0);
  REQUIRE(a["pairs"].size() == 1);
  const nlohmann::json& pair = a["pairs"][0];
  CHECK(pair["tracker_a"] == "dlib");
  CHECK(pair["tracker_b"] == "replay");
  CHECK(pair["frames"]["both"] == 250);
  CHECK(pair["landmarks"]["mean_nme"].get<double>() < 1e-9);
  CHECK(pair["landmarks"]["regions"].size() == 5);
  REQUIRE(pair["measures"].contains("procrustes_asym"));
  REQUIRE(pair["measures"].contains("texture_asym_mean"));
  REQUIRE(pair["measures"].contains("movement_laterality"));
  for (const auto& [column, m] : pair["measures"].items()) {
    CAPTURE(column);
    CHECK(m["pairs"].get<int>() >= 240);
    // The texture median: the pose mask compares a triangle's pixels or not by a threshold,
    // and rounding the landmarks can move a triangle at the threshold across it (the
    // median moves with the pairs; on the demo r = 0.998).
    const double bar = column == "texture_asym_median" ? 0.99 : 0.99999;
    CHECK(m["pearson"].get<double>() > bar);
    CHECK(m["icc_2_1"].get<double>() > bar);
    CHECK(m["icc_3_1"].get<double>() > bar);
    // The replayed landmarks are frames.csv's, rounded to 1e-4 px: texture values move by
    // up to 1e-4 grey levels.
    CHECK(std::abs(m["bland_altman"]["bias"].get<double>()) < 1e-3);
  }
  // agreement.csv: a row per region and per measure value.
  const std::string csv = ReadFile(dir + "/cmp/agreement.csv");
  CHECK(csv.rfind("tracker_a,tracker_b,quantity,frames,mean_nme,pearson,spearman,icc_2_1,icc_3_1,bias,sd,lower,upper\n", 0) == 0);
  CHECK(csv.find("dlib,replay,landmarks,250,0,") != std::string::npos);
  CHECK(csv.find("dlib,replay,landmarks_mouth,250,0,") != std::string::npos);
  // Pearson 1 to the digits written (Spearman can lose a few 1e-6 where rounding the
  // landmarks to 1e-4 px swaps two nearly equal frames).
  CHECK(csv.find("dlib,replay,procrustes_asym,250,,1,") != std::string::npos);

  // The compare report: the per-tracker asymmetry plot, a Bland-Altman plot, links to each
  // tracker's own report; every file it names exists.
  const std::string html = ReadFile(dir + "/cmp/report.html");
  for (const char* link : {"plots/asymmetry_by_tracker.png", "plots/bland_altman_dlib_replay.png", "plots/bland_altman_dlib_replay.svg",
                           "dlib/report.html", "replay/report.html", "agreement.json"}) {
    CAPTURE(link);
    CHECK(html.find(std::string("\"") + link + "\"") != std::string::npos);
    CHECK(std::filesystem::exists(dir + "/cmp/" + link));
  }
  CHECK(std::filesystem::exists(dir + "/cmp/dlib/plots/asymmetry_by_frame.png"));

  // report rebuilds the whole compare folder.
  std::filesystem::remove_all(dir + "/cmp/plots");
  std::filesystem::remove(dir + "/cmp/dlib/report.html");
  const std::string rebuilt = RunHemiface("report '" + dir + "/cmp'").output;
  CHECK(rebuilt.find("(2 plots; each tracker's report in its folder)") != std::string::npos);  // by tracker, one pair
  CHECK(ReadFile(dir + "/cmp/report.html") == html);
  CHECK(std::filesystem::exists(dir + "/cmp/dlib/report.html"));
  CHECK(std::filesystem::exists(dir + "/cmp/plots/bland_altman_dlib_replay.svg"));

  // A second run into the same folder needs --overwrite.
  r = RunHemiface("compare " + Demo() + " --trackers dlib,replay --landmarks '" + dir + "/measured/frames.csv' -q --out '" + dir +
                  "/cmp'");
  CHECK(r.exit_code == 5);
  CHECK(r.output.find("pass --overwrite") != std::string::npos);
}

TEST_CASE("compare refuses bad requests with one line and its exit code") {
  const std::string dir = hemiface::testing::FreshDir("cli_compare_bad");
  const std::string out = " --out '" + dir + "/out'";
  ExpectOneLineError("compare " + Demo() + " --trackers dlib" + out, 2, "--trackers needs at least 2 trackers");
  ExpectOneLineError("compare " + Demo() + " --trackers dlib,dlib" + out, 2, "--trackers names 'dlib' twice");
  ExpectOneLineError("compare " + Demo() + " --trackers dlib,aan" + out, 2, "unknown tracker 'aan'; known: aam, asm, dlib, replay");
  ExpectOneLineError("compare " + Demo() + " --trackers dlib,replay" + out, 2, "'replay' needs --landmarks FILE");
  ExpectOneLineError("compare " + Demo() + " --trackers dlib,replay --landmarks x.csv --model-aam m.aam" + out, 2,
                     "--model-aam given but 'aam' is not among --trackers");
  ExpectOneLineError("compare " + Demo() + " --trackers dlib,aam" + out, 2, "aam: --model is required");
  ExpectOneLineError("compare " + Demo() + " --trackers dlib,asm --model-asm '" + dir + "/none.asm'" + out, 4, "does not exist");
  ExpectOneLineError("compare '" + dir + "/none.mp4' --trackers dlib,asm" + out, 3, "none.mp4");
  ExpectOneLineError("compare " + Demo() + " --trackers dlib,replay --landmarks x.csv --model m.dat" + out, 2, "unknown option");
  CHECK_FALSE(std::filesystem::exists(dir + "/out/agreement.json"));
}
