// The robustness list of issue 7 that needs whole runs: inputs cut short, without a face, with
// the face leaving or with two faces; models of another version or scheme; bad .pts and
// replay files given on the command line; a full disk; an interrupt and --resume. Each checks
// the exit code, the one line on stderr, and that no output calls itself complete when it
// is not.

#include <doctest/doctest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "framework/io/frames_table.h"
#include "framework/util/binary_io.h"
#include "tests/support/test_support.h"

using hemiface::testing::Quote;
namespace fs = std::filesystem;
using hemiface::testing::ExpectOneLineError;
using hemiface::testing::ReadJsonFile;
using hemiface::testing::CsvRows;
using hemiface::testing::ReadTextFile;
using hemiface::testing::SpawnHemiface;
using hemiface::testing::WaitForExit;
using hemiface::testing::RunHemiface;

namespace {

constexpr int kInput = 3, kModel = 4, kOutput = 5, kData = 6, kTruncated = 7, kNoFace = 8, kInterrupted = 130;

void Shell(const std::string& command) {
  INFO(command);
  REQUIRE(std::system(command.c_str()) == 0);
}

// The first `bytes` bytes of `from`.
void CopyPrefix(const std::string& from, const std::string& to, uintmax_t bytes) {
  std::ifstream in(from, std::ios::binary);
  std::string data(static_cast<size_t>(bytes), '\0');
  in.read(data.data(), static_cast<std::streamsize>(bytes));
  std::ofstream(to, std::ios::binary).write(data.data(), static_cast<std::streamsize>(bytes));
}

// Writes an MJPEG .avi of the demo video's first `frames` frames, each passed through `edit`
// (frame index, image) -> image.
template <typename Edit>
void WriteEditedDemo(const std::string& path, int frames, Edit edit) {
  cv::VideoCapture in(hemiface::testing::DemoVideo(), cv::CAP_FFMPEG);
  REQUIRE(in.isOpened());
  cv::VideoWriter out;
  cv::Mat image;
  for (int i = 0; i < frames && in.read(image); ++i) {
    const cv::Mat edited = edit(i, image);
    if (!out.isOpened()) REQUIRE(out.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25, edited.size()));
    out.write(edited);
  }
}

std::string Measure(const std::string& input, const std::string& out, const std::string& extra = "") {
  return "measure " + Quote(input) + " --out " + Quote(out) + " --quiet --no-report " + extra;
}

}  // namespace

TEST_CASE("a video cut at half its bytes: the frames before the cut are measured, the rest reported") {
  const std::string dir = hemiface::testing::FreshDir("robust_truncated");
  // An MP4 with its index first (as cameras and `-movflags +faststart` write it) and a
  // Matroska file still say how many frames they had; the frames before the cut decode.
  for (const std::string kind : {"faststart.mp4", "mkv"}) {
    CAPTURE(kind);
    const std::string whole = dir + "/whole." + kind, half = dir + "/half." + kind, out = dir + "/out_" + kind;
    Shell("ffmpeg -nostdin -y -loglevel error -i " + Quote(hemiface::testing::DemoVideo()) + " -c copy " +
          (kind == "mkv" ? "" : "-movflags +faststart ") + Quote(whole));
    CopyPrefix(whole, half, fs::file_size(whole) / 2);
    const auto r = RunHemiface(Measure(half, out));
    INFO(r.output);
    CHECK(r.exit_code == kTruncated);
    CHECK(r.output.find("hemiface: the input ended at frame ") != std::string::npos);
    CHECK(r.output.find("of the 250 its container announces (a file cut short?); results cover frames 0-") !=
          std::string::npos);
    const nlohmann::json summary = ReadJsonFile(out + "/summary.json");
    CHECK(summary["status"] == "truncated");
    const int64_t frames = summary["frames"]["total"].get<int64_t>();
    CHECK(frames > 90);   // about half the frames are before the cut
    CHECK(frames < 160);
    CHECK(summary["frames"]["success"] == frames);  // the face is in all of them
    CHECK(CsvRows(out + "/frames.csv") == static_cast<size_t>(frames));
    CHECK(hemiface::ReadFramesCsv(out + "/frames.csv").frame.back() == frames - 1);
  }
  // FFmpeg writes an MP4's index last by default: cut short, no frame can be read at all.
  const std::string half_mp4 = dir + "/half.mp4";
  CopyPrefix(hemiface::testing::DemoVideo(), half_mp4, fs::file_size(hemiface::testing::DemoVideo()) / 2);
  ExpectOneLineError(Measure(half_mp4, dir + "/out_mp4"), kInput, "an MP4 without its index (moov box)");
  CHECK_FALSE(fs::exists(dir + "/out_mp4"));
}

TEST_CASE("a video with no face at all: every frame says so, and the run's exit code too") {
  const std::string dir = hemiface::testing::FreshDir("robust_no_face");
  const std::string video = dir + "/wall.mp4";
  Shell("ffmpeg -nostdin -y -loglevel error -f lavfi -i testsrc2=size=320x240:rate=25 -frames:v 40 -pix_fmt yuv420p " +
        Quote(video));
  // The movement measure needs a neutral face first: without one it cannot start.
  ExpectOneLineError(Measure(video, dir + "/out", "-m all"), kData,
                     "no face in the first 3 s to choose a neutral face from; give --neutral-frame or --neutral-landmarks");
  CHECK_FALSE(fs::exists(dir + "/out"));
  const auto r = RunHemiface(Measure(video, dir + "/out", "-m procrustes,texture"));
  INFO(r.output);
  CHECK(r.exit_code == kNoFace);
  CHECK(r.output.find("hemiface: no face was found in any of the 40 frames") != std::string::npos);
  const nlohmann::json summary = ReadJsonFile(dir + "/out/summary.json");
  CHECK(summary["status"] == "complete");  // every frame was looked at
  CHECK(summary["frames"]["success"] == 0);
  CHECK(summary["frames"]["failure_reasons"]["no face detected"] == 40);
  const hemiface::FramesTable table = hemiface::ReadFramesCsv(dir + "/out/frames.csv");
  REQUIRE(table.frame.size() == 40);
  for (size_t i = 0; i < table.frame.size(); ++i) {
    CHECK_FALSE(table.success[i]);
    for (const auto& column : table.values) CHECK(std::isnan(column[i]));  // empty, never zero
  }
}

TEST_CASE("the face leaves and comes back: those frames have no values, none interpolated") {
  const std::string dir = hemiface::testing::FreshDir("robust_face_leaves");
  const std::string video = dir + "/leaves.avi";
  WriteEditedDemo(video, 120, [](int i, const cv::Mat& image) {
    return i >= 40 && i < 70 ? cv::Mat(image.size(), image.type(), cv::Scalar(128, 128, 128)) : image.clone();
  });
  const auto r = RunHemiface(Measure(video, dir + "/out", "-m procrustes,movement"));
  INFO(r.output);
  CHECK(r.exit_code == 0);
  const nlohmann::json summary = ReadJsonFile(dir + "/out/summary.json");
  CHECK(summary["status"] == "complete");
  CHECK(summary["frames"]["total"] == 120);
  CHECK(summary["frames"]["failed"] == 30);
  CHECK(summary["statistics"]["procrustes_asym"]["count"] == 90);
  const hemiface::FramesTable table = hemiface::ReadFramesCsv(dir + "/out/frames.csv");
  REQUIRE(table.frame.size() == 120);
  for (int i = 0; i < 120; ++i) {
    CAPTURE(i);
    const bool away = i >= 40 && i < 70;
    CHECK(table.success[i] == !away);
    // Every value is empty without the face; with it, the shape asymmetry and the movement
    // have values (the laterality may be empty when neither half moves).
    if (away)
      for (const auto& column : table.values) CHECK(std::isnan(column[i]));
    else
      for (size_t c = 0; c < table.values.size(); ++c)
        if (table.value_columns[c] == "procrustes_asym" || table.value_columns[c] == "movement")
          CHECK_FALSE(std::isnan(table.values[c][i]));
  }
}

TEST_CASE("two faces: --face chooses one, and the summary counts the detections that saw several") {
  const std::string dir = hemiface::testing::FreshDir("robust_two_faces");
  const std::string video = dir + "/two.avi";
  // The demo frame and, beside it, the same frame at 70%: two faces of different sizes.
  WriteEditedDemo(video, 30, [](int, const cv::Mat& image) {
    cv::Mat canvas(image.rows, image.cols * 2, image.type(), cv::Scalar(128, 128, 128));
    image.copyTo(canvas(cv::Rect(0, 0, image.cols, image.rows)));
    cv::Mat small;
    cv::resize(image, small, cv::Size(), 0.7, 0.7, cv::INTER_AREA);
    small.copyTo(canvas(cv::Rect(image.cols + 40, 50, small.cols, small.rows)));
    return canvas;
  });
  for (const std::string face : {"largest", "rightmost"}) {
    CAPTURE(face);
    const std::string out = dir + "/out_" + face;
    const auto r = RunHemiface(Measure(video, out, "--face " + face + " --detect-every-frame"));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const nlohmann::json summary = ReadJsonFile(out + "/summary.json");
    CHECK(summary["frames"]["success"] == 30);
    CHECK(summary["tracker"]["settings"]["run_counts"]["detections_with_several_faces"] == 30);
    const std::vector<hemiface::Points> points = hemiface::testing::ReadFrameLandmarks(out + "/frames.csv");
    for (const auto& p : points) {
      REQUIRE(p.rows() == 68);
      // The larger face is the left one (x < 640), the rightmost the smaller one.
      if (face == "largest") CHECK(p.col(0).maxCoeff() < 640);
      else CHECK(p.col(0).minCoeff() > 640);
    }
  }
}

TEST_CASE("a model of another format version or landmark scheme is refused before any output") {
  const std::string dir = hemiface::testing::FreshDir("robust_model_header");
  const std::string demo = hemiface::testing::DemoVideo();
  struct Case {
    std::string tracker, magic;
  };
  for (const Case& c : {Case{"aam", "hemiface-aam-model"}, Case{"asm", "hemiface-asm-model"}}) {
    CAPTURE(c.tracker);
    const std::string upper = c.tracker == "aam" ? "AAM" : "ASM";
    auto write = [&](const std::string& name, int version, const std::string& scheme) {
      std::ofstream file(dir + "/" + name, std::ios::binary);
      hemiface::BinaryWriter writer(file, "model");
      writer.Header(c.magic, version, scheme);
      return dir + "/" + name;
    };
    const std::string future = write(c.tracker + "_v99", 99, "ibug68");
    ExpectOneLineError(Measure(demo, dir + "/o", "--tracker " + c.tracker + " --model " + Quote(future)), kModel,
                       upper + " model format version 99; this build reads " + "versions 1 to 2");
    const std::string other = write(c.tracker + "_scheme", 1, "mpeg4-fba");
    ExpectOneLineError(Measure(demo, dir + "/o", "--tracker " + c.tracker + " --model " + Quote(other)), kModel,
                       "is for scheme 'mpeg4-fba', not 'ibug68'");
    // A valid header cut short after it.
    const std::string cut = write(c.tracker + "_cut", 1, "ibug68");
    ExpectOneLineError(Measure(demo, dir + "/o", "--tracker " + c.tracker + " --model " + Quote(cut)), kModel, "truncated");
  }
  CHECK_FALSE(fs::exists(dir + "/o"));
}

TEST_CASE("bad .pts and replay files given on the command line are data errors naming the line") {
  const std::string dir = hemiface::testing::FreshDir("robust_bad_files");
  const std::string demo = hemiface::testing::DemoVideo();
  const hemiface::Points face = hemiface::testing::RealFace68();
  auto pts = [&](const std::string& name, int points, const std::string& first_line) {
    std::ofstream file(dir + "/" + name);
    file << "version: 1\nn_points: " << points << "\n{\n";
    for (int i = 0; i < points; ++i)
      file << (i == 0 && !first_line.empty() ? first_line : std::to_string(face(i, 0)) + " " + std::to_string(face(i, 1)))
           << "\n";
    file << "}\n";
    return dir + "/" + name;
  };
  auto neutral = [&](const std::string& path) { return Measure(demo, dir + "/o", "-m movement --neutral-landmarks " + Quote(path)); };
  ExpectOneLineError(neutral(pts("count.pts", 67, "")), kData, "67 points");
  ExpectOneLineError(neutral(pts("word.pts", 68, "171.5 abc")), kData, "line 4");
  ExpectOneLineError(neutral(pts("nan.pts", 68, "nan 200")), kData, "line 4");
  ExpectOneLineError(neutral(pts("inf.pts", 68, "171 inf")), kData, "line 4");

  // A replay CSV whose rows are out of order, or lack a landmark column.
  const std::string frames = dir + "/frames.csv";
  REQUIRE(RunHemiface(Measure(demo, dir + "/run")).exit_code == 0);
  const std::string text = ReadTextFile(dir + "/run/frames.csv");
  // Frames 100 and 101 (4 s in, after the first 3 s that the pose step's identity is fitted on)
  // swapped.
  size_t row1 = 0;
  for (int line = 0; line <= 100; ++line) row1 = text.find('\n', row1) + 1;
  const size_t row2 = text.find('\n', row1) + 1, row3 = text.find('\n', row2) + 1;
  std::ofstream(dir + "/swapped.csv") << text.substr(0, row1) << text.substr(row2, row3 - row2) << text.substr(row1, row2 - row1)
                                      << text.substr(row3);
  // --quiet: under the sanitizers frame 100 comes after the first progress line.
  ExpectOneLineError("measure " + Quote(demo) + " --tracker replay --landmarks " + Quote(dir + "/swapped.csv") +
                         " --quiet --out " + Quote(dir + "/o"),
                     kData, "line 102: frame 101 follows frame 99; rows must be in order");
  // The replay file is read as the run goes: the rows before the bad one are written, and the
  // summary says the run failed. (A bad row in the first 3 s is found before the run starts,
  // by the pose step's first pass, and nothing is written.)
  const nlohmann::json failed = ReadJsonFile(dir + "/o/summary.json");
  CHECK(failed["status"] == "failed");
  CHECK(failed["error"].get<std::string>().find("rows must be in order") != std::string::npos);
  fs::remove_all(dir + "/o");
  std::string no_y67 = text;
  const size_t column = no_y67.find(",y_67");
  REQUIRE(column != std::string::npos);
  no_y67.replace(column, 5, ",z_67");
  std::ofstream(dir + "/no_y67.csv") << no_y67;
  ExpectOneLineError("measure " + Quote(demo) + " --tracker replay --landmarks " + Quote(dir + "/no_y67.csv") +
                         " --out " + Quote(dir + "/o"),
                     kData, "y_67");
  CHECK_FALSE(fs::exists(dir + "/o"));
}

TEST_CASE("a full disk: one line, exit 5, summary.json says the run failed, and --resume completes it") {
  const std::string dir = hemiface::testing::FreshDir("robust_full_disk");
  const std::string demo = hemiface::testing::DemoVideo();
  // A write error: the file-size limit stops frames.csv at 100 KiB (about 60 rows).
  const std::string out = dir + "/limited";
  // RunHemiface runs through the shell: `ulimit` before it limits the hemiface process.
  const auto r = RunHemiface(Measure(demo, out), "ulimit -f 100;");
  INFO(r.output);
  CHECK(r.exit_code == kOutput);
  CHECK(r.output.find("hemiface: write error on '" + out + "/frames.csv': File too large") != std::string::npos);
  CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
  const nlohmann::json summary = ReadJsonFile(out + "/summary.json");
  CHECK(summary["status"] == "failed");
  CHECK(summary["error"].get<std::string>().find("File too large") != std::string::npos);
  // With the space back, --resume completes it: a row cut short by the failed write is dropped.
  const auto resumed = RunHemiface(Measure(demo, out, "--resume"));
  INFO(resumed.output);
  CHECK(resumed.exit_code == 0);
  CHECK(ReadJsonFile(out + "/summary.json")["status"] == "complete");
  const hemiface::FramesTable table = hemiface::ReadFramesCsv(out + "/frames.csv");
  REQUIRE(table.frame.size() == 250);
  for (size_t i = 0; i < table.frame.size(); ++i) CHECK(table.frame[i] == static_cast<int64_t>(i));

  // A small filesystem that fills up (root may mount a tmpfs; elsewhere this part is skipped).
  const std::string small = dir + "/small_fs";
  fs::create_directories(small);
  if (mount("tmpfs", small.c_str(), "tmpfs", 0, "size=64k") != 0) {
    MESSAGE("SKIPPED the small-filesystem part: cannot mount a tmpfs here (not root?); the write-error part ran");
    return;
  }
  const auto full = RunHemiface(Measure(demo, small + "/out"));
  INFO(full.output);
  CHECK(full.exit_code == kOutput);
  CHECK(full.output.find("No space left on device") != std::string::npos);
  CHECK(std::count(full.output.begin(), full.output.end(), '\n') == 1);
  // The summary could be written before the disk filled: it says "running" or "failed", never complete.
  if (fs::exists(small + "/out/summary.json")) CHECK(ReadJsonFile(small + "/out/summary.json")["status"] != "complete");
  umount(small.c_str());
}


TEST_CASE("SIGINT mid-run leaves a valid prefix and an interrupted summary; --resume completes it") {
  const std::string dir = hemiface::testing::FreshDir("robust_interrupt");
  const std::string video = dir + "/long.mp4";  // the demo four times: 1,000 frames
  Shell("ffmpeg -nostdin -y -loglevel error -stream_loop 3 -i " + Quote(hemiface::testing::DemoVideo()) + " -c copy " +
        Quote(video));
  const std::string whole = dir + "/whole", out = dir + "/out";
  const std::vector<std::string> run = {"measure", video, "-m", "all", "--no-report", "--quiet"};
  auto with_out = [&](std::vector<std::string> args, const std::string& folder) {
    args.insert(args.end(), {"--out", folder});
    return args;
  };
  REQUIRE(WaitForExit(SpawnHemiface(with_out(run, whole), dir + "/whole.log")) == 0);

  const pid_t pid = SpawnHemiface(with_out(run, out), dir + "/run.log");
  // Interrupt once about 100 rows are written (each row is flushed as it is written).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (!(fs::exists(out + "/frames.csv") && CsvRows(out + "/frames.csv") >= 100) &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  REQUIRE(kill(pid, SIGINT) == 0);
  REQUIRE(WaitForExit(pid) == kInterrupted);
  const std::string log = ReadTextFile(dir + "/run.log");
  INFO(log);
  CHECK(log.find("hemiface: interrupted after ") != std::string::npos);
  CHECK(log.find("(continue with --resume)") != std::string::npos);
  nlohmann::json summary = ReadJsonFile(out + "/summary.json");
  CHECK(summary["status"] == "interrupted");
  const int64_t done = summary["frames"]["total"].get<int64_t>();
  CHECK(done >= 100);
  CHECK(done < 1000);
  const hemiface::FramesTable prefix = hemiface::ReadFramesCsv(out + "/frames.csv");  // throws if not valid
  CHECK(static_cast<int64_t>(prefix.frame.size()) == done);
  CHECK(prefix.frame.back() == done - 1);

  // Resuming with other options is refused; so is a second --resume of a complete run.
  ExpectOneLineError(Measure(video, out, "-m procrustes --resume"), 2, "--resume: option --measure differs");
  // A killed run can leave its last row cut short: --resume drops it.
  const std::string before = ReadTextFile(out + "/frames.csv");
  fs::resize_file(out + "/frames.csv", before.size() - 25);
  const auto resumed = RunHemiface(Measure(video, out, "-m all --resume"));
  INFO(resumed.output);
  REQUIRE(resumed.exit_code == 0);
  summary = ReadJsonFile(out + "/summary.json");
  CHECK(summary["status"] == "complete");
  CHECK(summary["resumed"]["from_frame"] == done - 1);
  CHECK(summary["resumed"]["earlier_runs"][0]["status"] == "interrupted");
  // The stop's checkpoint covers the row cut here, so it is not used: the tracker warms up.
  CHECK(summary["resumed"]["exact"] == false);
  CHECK(summary["resumed"]["why_not_exact"].get<std::string>().find("frames.csv is shorter than checkpoint.bin says") !=
        std::string::npos);
  CHECK_FALSE(fs::exists(out + "/checkpoint.bin"));  // removed when the run completed
  CHECK(summary["frames"]["total"] == 1000);
  const std::string after = ReadTextFile(out + "/frames.csv");
  const size_t kept = before.rfind('\n', before.size() - 2) + 1;  // the rows before the cut one
  CHECK(after.compare(0, kept, before, 0, kept) == 0);
  const hemiface::FramesTable table = hemiface::ReadFramesCsv(out + "/frames.csv");
  const hemiface::FramesTable reference = hemiface::ReadFramesCsv(whole + "/frames.csv");
  REQUIRE(table.frame.size() == 1000);
  for (size_t i = 0; i < 1000; ++i) REQUIRE(table.frame[i] == static_cast<int64_t>(i));
  // The tracker is warmed up on the 50 frames before the first new one, so it arrives
  // tracking, as the uninterrupted run did: the landmarks agree with that run's (without the
  // warm-up, the fresh detection at frame 100 put the jaw 67 px off for ten frames).
  double worst = 0;
  for (size_t i = 0; i < 1000; ++i)
    if (table.success[i] && reference.success[i])
      worst = std::max(worst, (table.landmarks[i] - reference.landmarks[i]).rowwise().norm().maxCoeff());
  CHECK(worst < 0.5);
  const nlohmann::json whole_summary = ReadJsonFile(whole + "/summary.json");
  CHECK(summary["frames"]["success"] == whole_summary["frames"]["success"]);
  CHECK(summary["statistics"]["procrustes_asym"]["count"] == whole_summary["statistics"]["procrustes_asym"]["count"]);
  CHECK(summary["statistics"]["procrustes_asym"]["mean"].get<double>() ==
        doctest::Approx(whole_summary["statistics"]["procrustes_asym"]["mean"].get<double>()).epsilon(0.01));
  CHECK(summary["measures"] == whole_summary["measures"]);  // the same neutral face
  // The pose step refitted the frames done, so its turn calibration covers every frame, as
  // the uninterrupted run's did.
  CHECK(summary["pose"]["run_counts"]["turn_calibration"]["frames"] ==
        whole_summary["pose"]["run_counts"]["turn_calibration"]["frames"]);
  ExpectOneLineError(Measure(video, out, "-m all --resume"), 2, "is complete, not interrupted; nothing to resume");
  ExpectOneLineError(Measure(video, dir + "/nothing", "--resume"), 2, "holds no run to resume");
  ExpectOneLineError(Measure(video, out, "-m all --resume --overwrite"), 2, "--resume and --overwrite exclude each other");
  ExpectOneLineError(Measure(video, out, "-m all --resume --overlay '" + dir + "/o.mp4'"), 2, "--overlay cannot be resumed");
  // A frames.csv without even a whole header line (killed at once) cannot be resumed.
  nlohmann::json running = ReadJsonFile(out + "/summary.json");
  running["status"] = "running";
  std::ofstream(out + "/summary.json") << running.dump();
  std::ofstream(out + "/frames.csv") << "frame,timest";
  ExpectOneLineError(Measure(video, out, "-m all --resume"), kData, "has no complete header line");
}

namespace {

// Whether two summaries of the same input agree in everything the run measured (not its
// times, command or resumption).
void CheckSameResults(const nlohmann::json& a, const nlohmann::json& b) {
  for (const char* key : {"frames", "statistics", "relations", "pose", "measures", "pre_pass"}) {
    INFO(std::string(key));
    if (std::string(key) == "pre_pass") {
      CHECK(a[key]["frames"] == b[key]["frames"]);
    } else {
      CHECK(a[key] == b[key]);
    }
  }
  CHECK(a["tracker"]["settings"] == b["tracker"]["settings"]);  // the run counts too
}

}  // namespace

TEST_CASE("killed or stopped, a run resumed from its checkpoint ends as the uninterrupted run did, to the byte") {
  const std::string dir = hemiface::testing::FreshDir("robust_checkpoint");
  const std::string video = dir + "/long.mp4";  // the demo four times: 1,000 frames
  Shell("ffmpeg -nostdin -y -loglevel error -stream_loop 3 -i " + Quote(hemiface::testing::DemoVideo()) + " -c copy " +
        Quote(video));
  const std::vector<std::string> run = {"measure", video, "-m", "all", "--no-report", "--quiet"};
  auto with = [&](std::vector<std::string> args, const std::vector<std::string>& extra) {
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  const std::string whole = dir + "/whole";
  REQUIRE(WaitForExit(SpawnHemiface(with(run, {"--out", whole}), dir + "/whole.log")) == 0);
  const std::string whole_csv = ReadTextFile(whole + "/frames.csv");
  const nlohmann::json whole_summary = ReadJsonFile(whole + "/summary.json");
  CHECK_FALSE(fs::exists(whole + "/checkpoint.bin"));
  for (const char* interval : {"0", "-1", "nan"})
    ExpectOneLineError(Measure(video, dir + "/never", std::string("--checkpoint-interval ") + interval), 2,
                       "--checkpoint-interval must be a number of seconds > 0");

  // Waits until `folder`'s frames.csv has `rows` rows (and, if asked, a checkpoint), then
  // sends `signal`; returns the exit code.
  auto stop_at = [&](const std::string& folder, const std::vector<std::string>& extra, int64_t rows, bool checkpoint,
                     int signal) {
    const pid_t pid = SpawnHemiface(with(run, with({"--out", folder}, extra)), folder + ".log");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
    while (!(fs::exists(folder + "/frames.csv") && static_cast<int64_t>(CsvRows(folder + "/frames.csv")) >= rows &&
             (!checkpoint || fs::exists(folder + "/checkpoint.bin"))) &&
           std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    REQUIRE(kill(pid, signal) == 0);
    return WaitForExit(pid);
  };
  auto resume = [&](const std::string& folder) {
    // Not --quiet: the line that says how it resumed.
    const auto resumed = RunHemiface("measure " + Quote(video) + " --out " + Quote(folder) + " -m all --no-report --resume");
    INFO(resumed.output);
    CHECK(resumed.exit_code == 0);
    return resumed.output;
  };

  {  // killed (SIGKILL) after a checkpoint: the rows after it are measured again, as the run would have
    const std::string out = dir + "/killed";
    CHECK(stop_at(out, {"--checkpoint-interval", "0.05"}, 300, true, SIGKILL) == 128 + SIGKILL);
    CHECK(ReadJsonFile(out + "/summary.json")["status"] == "running");
    CHECK(resume(out).find(" frames done), from its checkpoint") != std::string::npos);
    CHECK(ReadTextFile(out + "/frames.csv") == whole_csv);
    const nlohmann::json summary = ReadJsonFile(out + "/summary.json");
    CHECK(summary["status"] == "complete");
    CHECK(summary["resumed"]["exact"] == true);
    CHECK(summary["resumed"]["from_frame"].get<int64_t>() > 0);
    CheckSameResults(summary, whole_summary);
    CHECK_FALSE(fs::exists(out + "/checkpoint.bin"));
  }
  {  // stopped (SIGINT): the stop's checkpoint is after the last frame written
    const std::string out = dir + "/stopped";
    CHECK(stop_at(out, {}, 200, false, SIGINT) == kInterrupted);
    const nlohmann::json stopped = ReadJsonFile(out + "/summary.json");
    CHECK(stopped["status"] == "interrupted");
    REQUIRE(fs::exists(out + "/checkpoint.bin"));
    resume(out);
    CHECK(ReadTextFile(out + "/frames.csv") == whole_csv);
    const nlohmann::json summary = ReadJsonFile(out + "/summary.json");
    CHECK(summary["resumed"]["exact"] == true);
    CHECK(summary["resumed"]["from_frame"] == stopped["frames"]["total"]);
    CheckSameResults(summary, whole_summary);
  }
  {  // a damaged checkpoint: resumed as without one, and the summary says why
    const std::string out = dir + "/damaged";
    CHECK(stop_at(out, {}, 200, false, SIGINT) == kInterrupted);
    REQUIRE(fs::exists(out + "/checkpoint.bin"));
    std::ofstream(out + "/checkpoint.bin", std::ios::binary | std::ios::trunc) << "not a checkpoint";
    CHECK(resume(out).find(", not exactly: checkpoint.bin is unreadable") != std::string::npos);
    const nlohmann::json summary = ReadJsonFile(out + "/summary.json");
    CHECK(summary["status"] == "complete");
    CHECK(summary["resumed"]["exact"] == false);
    CHECK(summary["frames"]["total"] == 1000);
  }
}
