// `hemiface batch`: a manifest checked whole before anything runs; each row measured as
// `measure` measures it; the study's tables; reruns that skip, resume and retry rows.

#include <doctest/doctest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "tests/support/test_support.h"

using hemiface::testing::CsvRows;
using hemiface::testing::ExpectOneLineError;
using hemiface::testing::ReadJsonFile;
using hemiface::testing::ReadTextFile;
using hemiface::testing::RunHemiface;
using hemiface::testing::Quote;
namespace fs = std::filesystem;

namespace {

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Clips of the demo video (250 frames): `seconds` long from `start`.
void CutDemo(const std::string& path, double start, double seconds) {
  const std::string command = "ffmpeg -nostdin -y -loglevel error -ss " + std::to_string(start) + " -i " +
                              Quote(hemiface::testing::DemoVideo()) + " -t " + std::to_string(seconds) +
                              " -c:v libx264 -preset ultrafast " + Quote(path);
  REQUIRE(std::system(command.c_str()) == 0);
}

// A study folder's table as rows of fields (RFC 4180 quotes; no line breaks in fields).
std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields(1);
    bool quoted = false;
    for (size_t i = 0; i < line.size(); ++i) {
      if (quoted && line[i] == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (line[i] == '"') {
        quoted = !quoted;
      } else if (line[i] == ',' && !quoted) {
        fields.emplace_back();
      } else {
        fields.back() += line[i];
      }
    }
    rows.push_back(fields);
  }
  return rows;
}

std::string Cell(const std::vector<std::vector<std::string>>& table, size_t row, const std::string& column) {
  const auto& header = table[0];
  const auto it = std::find(header.begin(), header.end(), column);
  REQUIRE_MESSAGE(it != header.end(), "no column " << column);
  return table[row][static_cast<size_t>(it - header.begin())];
}

}  // namespace

TEST_CASE("a bad manifest stops the batch before anything runs: one line naming the line, exit 2") {
  const std::string dir = hemiface::testing::FreshDir("batch_manifest");
  CutDemo(dir + "/a.mp4", 0, 0.4);
  const std::string out = dir + "/study";
  auto expect = [&](const std::string& manifest, const std::string& text, const std::string& extra = "") {
    WriteText(dir + "/m.csv", manifest);
    ExpectOneLineError("batch " + Quote(dir + "/m.csv") + " --out " + Quote(out) + " " + extra, 2, text);
    CHECK_FALSE(fs::exists(out));
  };
  const std::string header = "subject,session,condition,video\n";
  expect(header + "s1,1,rest,a.mp4\ns1,1,rest,a.mp4\n", "line 3: subject 's1', session '1', condition 'rest' again (line 2)");
  expect(header + "s1,1,rest,a.mp4\ns2,1,rest,missing.mp4\n", "line 3: video 'missing.mp4' does not exist");
  expect("subject,session,condition,video,colour\ns1,1,rest,a.mp4,red\n", "line 1: unknown column 'colour'; known: subject");
  expect("subject,session,video\ns1,1,a.mp4\n", "line 1: no column 'condition'");
  expect(header + "s1,1,rest\n", "line 2: 3 fields where the header has 4");
  expect(header + "s1,1,,a.mp4\n", "line 2: empty condition");
  expect(header + "../up,1,rest,a.mp4\n", "line 2: subject '../up' cannot name a folder");
  expect(header + "s1,1,rest,\"a.mp4\n", "line 2: a quote is not closed");
  expect(header, "has no rows");
  expect("subject,session,condition,video,max_yaw\ns1,1,rest,a.mp4,wide\n",
         "line 2: the argument ('wide') for option '--max-yaw' is invalid");
  expect("subject,session,condition,video,write-3d\ns1,1,rest,a.mp4,maybe\n",
         "line 2: write-3d 'maybe' is neither yes (1, true, on) nor no (0, false, off)");
  expect("subject,session,condition,video,tracker\ns1,1,rest,a.mp4,dlb\n", "line 2: unknown tracker 'dlb'");
  expect("subject,session,condition,video,measure\ns1,1,rest,a.mp4,all\n",
         "line 2 sets measure, which the command line gives too", "-m procrustes");
  expect("subject,session,condition,video,model\ns1,1,rest,a.mp4,nothing.dat\n", "line 2: model 'nothing.dat' does not exist");
  ExpectOneLineError("batch " + Quote(dir + "/none.csv") + " --out " + Quote(out), 2, "cannot read manifest");
  ExpectOneLineError("batch " + Quote(dir + "/m.csv"), 2, "missing --out DIR");
  ExpectOneLineError("batch " + Quote(dir + "/m.csv") + " --out x --resume", 2, "unknown option '--resume'");
}

TEST_CASE("a study: each row as measure measures it, the study's tables, a failed row reported, a rerun skipping") {
  const std::string dir = hemiface::testing::FreshDir("batch_study");
  CutDemo(dir + "/a.mp4", 0, 1.2);
  CutDemo(dir + "/b.mp4", 2, 1.2);
  CutDemo(dir + "/c.mp4", 4, 1.6);
  WriteText(dir + "/not_a_video.mp4", "not a video");
  // Quoted cells (as R's write.csv writes them), a comma in one, a per-row option column.
  WriteText(dir + "/m.csv",
            "\"subject\",\"session\",\"condition\",\"video\",\"neutral_frame\"\n"
            "\"s1\",\"1\",\"rest\",\"a.mp4\",\"0\"\n"
            "s1,1,\"funny, loud\",b.mp4,5\n"
            "# a comment line\n"
            "s2,1,rest,c.mp4,\n"
            "s3,1,rest,not_a_video.mp4,\n");
  const std::string out = dir + "/study";
  const std::string batch = "batch " + Quote(dir + "/m.csv") + " --out " + Quote(out) + " --jobs 2 -m procrustes,movement --no-report";
  const auto first = RunHemiface(batch);
  INFO(first.output);
  CHECK(first.exit_code == 9);  // one row failed, the others complete
  CHECK(first.output.find("hemiface: s3/1_rest (manifest line 6) failed: cannot decode") != std::string::npos);
  CHECK(first.output.find("[4/4]") != std::string::npos);

  // The row as measure measures it: the same frames.csv, byte for byte.
  const auto direct = RunHemiface("measure " + Quote(dir + "/b.mp4") + " --out " + Quote(dir + "/direct") +
                                  " -m procrustes,movement --no-report --neutral-frame 5 --quiet");
  REQUIRE(direct.exit_code == 0);
  CHECK(ReadTextFile(out + "/s1/1_funny, loud/frames.csv") == ReadTextFile(dir + "/direct/frames.csv"));

  const auto study = ReadCsv(out + "/study.csv");
  REQUIRE(study.size() == 5);
  CHECK(Cell(study, 1, "subject") == "s1");
  CHECK(Cell(study, 2, "condition") == "funny, loud");
  CHECK(Cell(study, 1, "state") == "complete");
  CHECK(Cell(study, 4, "state") == "failed");
  CHECK(Cell(study, 4, "reason").find("cannot decode") != std::string::npos);
  const nlohmann::json summary = ReadJsonFile(out + "/s2/1_rest/summary.json");
  CHECK(Cell(study, 3, "frames") == std::to_string(summary["frames"]["total"].get<int>()));
  CHECK(std::stod(Cell(study, 3, "procrustes_asym_mean")) ==
        doctest::Approx(summary["statistics"]["procrustes_asym"]["mean"].get<double>()).epsilon(1e-5));
  CHECK(std::stod(Cell(study, 3, "share_left_moves_more")) ==
        doctest::Approx(summary["relations"]["share_left_moves_more"]["value"].get<double>()).epsilon(1e-5));

  // Every frame of the complete rows, tidy, without the landmark coordinates.
  const auto frames = ReadCsv(out + "/study_frames.csv");
  size_t expected = 0;
  for (const char* row : {"s1/1_rest", "s1/1_funny, loud", "s2/1_rest"}) expected += CsvRows(out + "/" + row + "/frames.csv");
  CHECK(frames.size() - 1 == expected);
  CHECK(frames[0][0] == "subject");
  CHECK(std::find(frames[0].begin(), frames[0].end(), "procrustes_asym") != frames[0].end());
  CHECK(std::find(frames[0].begin(), frames[0].end(), "x_0") == frames[0].end());
  CHECK(Cell(frames, frames.size() - 1, "subject") == "s2");

  // The study's statistics from the complete rows (the units' own tests check the numbers).
  const nlohmann::json statistics = ReadJsonFile(out + "/study.json");
  CHECK(statistics["rows_analysed"] == 3);
  const auto& anova = statistics["procrustes_anova"];
  REQUIRE(anova.is_object());
  CHECK(anova["subjects"] == nlohmann::json({"s1", "s2"}));
  CHECK(anova["table"][1]["effect"] == "side");
  CHECK(anova["table"][1]["df"] == 66);  // q = 2 x 29 pairs + 10 midline points - 2
  CHECK(anova["replicates_per_subject"].get<int>() >= 2);
  CHECK(statistics["directional_asymmetry"]["subjects"].size() == 2);
  const auto& contrast = statistics["conditions"]["procrustes_asym"]["contrasts"][0];
  CHECK(contrast["subjects"] == 1);  // only s1 has both conditions: no test
  CHECK(contrast["p"].is_null());
  CHECK(first.output.find("study.json (Procrustes ANOVA, 2 subjects x") != std::string::npos);
  CHECK_FALSE(fs::exists(out + "/report.html"));  // --no-report: no study report either

  // A rerun measures nothing again (and the failed row fails again), same tables.
  const std::string table = ReadTextFile(out + "/study.csv");
  const auto second = RunHemiface(batch);
  CHECK(second.exit_code == 9);
  CHECK(second.output.find("s1/1_rest: complete, done before") != std::string::npos);
  CHECK(ReadTextFile(out + "/study.csv") == table);
  // Another option for every row: each is measured again.
  const auto third = RunHemiface(batch + " --procrustes-regions mouth");
  CHECK(third.output.find("s1/1_rest: complete, done before") == std::string::npos);
  CHECK(ReadJsonFile(out + "/batch.json")["rows"][0]["action"] == "its options changed");
}

TEST_CASE("a batch interrupted (SIGINT) or killed (SIGKILL) mid-row finishes on a rerun") {
  const std::string dir = hemiface::testing::FreshDir("batch_resume");
  for (const char* name : {"a", "b", "c"}) CutDemo(dir + "/" + name + ".mp4", 0, 10);
  WriteText(dir + "/m.csv", "subject,session,condition,video\ns1,1,x,a.mp4\ns1,1,y,b.mp4\ns2,1,x,c.mp4\n");
  // Checkpoints every 50 ms, so that a row killed after 60 frames has one (the default is 5 s).
  const std::string options = " --jobs 2 -m all --no-report --checkpoint-interval 0.05";
  const std::vector<std::string> batch = {"batch", dir + "/m.csv", "--jobs", "2", "-m", "all", "--no-report",
                                          "--checkpoint-interval", "0.05", "--out"};
  auto with_out = [&](const std::string& out) {
    std::vector<std::string> args = batch;
    args.push_back(out);
    return args;
  };
  REQUIRE(hemiface::testing::WaitForExit(hemiface::testing::SpawnHemiface(with_out(dir + "/whole"), dir + "/whole.log")) == 0);
  const std::string whole = ReadTextFile(dir + "/whole/study.csv");
  const std::string whole_frames = ReadTextFile(dir + "/whole/s1/1_x/frames.csv");

  // Stops the batch into `out` with `signal` once its first row has written 60 frames and a
  // checkpoint (the second row runs beside it; the third has not started).
  auto stop_mid_row = [&](const std::string& out, int signal) {
    const int pid = hemiface::testing::SpawnHemiface(with_out(out), dir + "/stopped.log");
    const std::string frames = out + "/s1/1_x/frames.csv";
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(600);
    while (!(fs::exists(frames) && CsvRows(frames) >= 60 && fs::exists(out + "/s1/1_x/checkpoint.bin")) &&
           std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    REQUIRE(kill(pid, signal) == 0);
    return hemiface::testing::WaitForExit(pid);
  };
  auto rerun = [&](const std::string& out, const std::string& extra) {
    const auto r = RunHemiface("batch " + Quote(dir + "/m.csv") + options + " --out " + Quote(out) + extra);
    INFO(r.output);
    CHECK(r.exit_code == 0);
    return r.output;
  };
  auto action_of_first_row = [](const std::string& out) {
    return ReadJsonFile(out + "/batch.json")["rows"][0]["action"].get<std::string>();
  };

  // SIGINT: the rows at hand stop after their frame (interrupted, resumable), exit 130.
  const std::string interrupted = dir + "/interrupted";
  CHECK(stop_mid_row(interrupted, SIGINT) == 130);
  CHECK(ReadTextFile(dir + "/stopped.log").find("batch interrupted with") != std::string::npos);
  CHECK(ReadJsonFile(interrupted + "/s1/1_x/summary.json")["status"] == "interrupted");
  CHECK_FALSE(fs::exists(interrupted + "/s2/1_x/summary.json"));
  // A rerun goes on from the cut rows' checkpoints: the same table as the whole run's, to the
  // last digit.
  CHECK(rerun(interrupted, "").find("s1/1_x: complete") != std::string::npos);
  CHECK(action_of_first_row(interrupted) == "interrupted, resumed from its checkpoint");
  CHECK(ReadJsonFile(interrupted + "/s1/1_x/summary.json")["resumed"]["exact"] == true);
  CHECK(ReadTextFile(interrupted + "/study.csv") == whole);
  CHECK(ReadTextFile(interrupted + "/study_frames.csv") == ReadTextFile(dir + "/whole/study_frames.csv"));

  // SIGKILL: the cut rows say "running"; a rerun goes on from their last checkpoint, and the
  // rows after it are measured again: the same table and frames.
  const std::string killed = dir + "/killed";
  CHECK(stop_mid_row(killed, SIGKILL) == 128 + SIGKILL);
  CHECK(ReadJsonFile(killed + "/s1/1_x/summary.json")["status"] == "running");
  CHECK(rerun(killed, "").find("s1/1_x: complete") != std::string::npos);
  CHECK(action_of_first_row(killed) == "interrupted, resumed from its checkpoint");
  CHECK(ReadTextFile(killed + "/s1/1_x/frames.csv") == whole_frames);
  CHECK(ReadTextFile(killed + "/study.csv") == whole);
  // Another checkpoint interval changes no result: a rerun with the default skips every row.
  const auto again = RunHemiface("batch " + Quote(dir + "/m.csv") + " --jobs 2 -m all --no-report --out " + Quote(killed));
  CHECK(again.exit_code == 0);
  CHECK(again.output.find("s1/1_x: complete, done before") != std::string::npos);
  CHECK(again.output.find("s2/1_x: complete, done before") != std::string::npos);

  // Without a checkpoint a killed row is measured again from its first frame, or, with
  // --resume-interrupted, continued after its last row (measure --resume): its frames done
  // are kept, the row is complete.
  for (const std::string mode : {"", " --resume-interrupted"}) {
    const std::string out = dir + "/killed_without" + (mode.empty() ? "" : "_resumed");
    CHECK(stop_mid_row(out, SIGKILL) == 128 + SIGKILL);
    fs::remove(out + "/s1/1_x/checkpoint.bin");
    const std::string prefix = ReadTextFile(out + "/s1/1_x/frames.csv");
    const std::string output = rerun(out, mode);
    CHECK(output.find("s1/1_x: complete") != std::string::npos);
    const nlohmann::json summary = ReadJsonFile(out + "/s1/1_x/summary.json");
    CHECK(summary["status"] == "complete");
    CHECK(summary["frames"]["total"] == 250);
    if (mode.empty()) {
      CHECK(action_of_first_row(out) == "interrupted (no checkpoint.bin)");
      CHECK_FALSE(summary.contains("resumed"));
      CHECK(ReadTextFile(out + "/study.csv") == whole);
    } else {
      CHECK(output.find(", resumed") != std::string::npos);
      CHECK(summary["resumed"]["earlier_runs"][0]["status"] == "running");
      CHECK(summary["resumed"]["exact"] == false);
      const size_t kept = prefix.rfind('\n') + 1;  // the whole rows written before the kill
      CHECK(ReadTextFile(out + "/s1/1_x/frames.csv").compare(0, kept, prefix, 0, kept) == 0);
    }
    // The row that had not started is measured whole, as in the uninterrupted run.
    CHECK(ReadTextFile(out + "/s2/1_x/frames.csv") == ReadTextFile(dir + "/whole/s2/1_x/frames.csv"));
  }
}
