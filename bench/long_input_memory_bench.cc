// hemiface_long_input_memory_bench [--hemiface PATH] [--work DIR] [--minutes N]
//
// Issue 7, long input: does `hemiface measure` keep flat memory over a long video? Generates a
// 1-minute video of a real face that moves and changes expression (`hemiface phantom` from the
// packaged photo, then the demo video's pan, zoom and roll by ffmpeg), loops it N times
// (default 20) without re-encoding, runs the real `hemiface measure` binary on both as a child
// process with the default tracker and `-m all --no-report --quiet`, and compares the child's
// peak RSS (wait4's ru_maxrss). It also samples VmRSS from /proc/PID/status while the child
// runs and compares the last tenth of each run (steady state), since the peak may come from
// start-up and hide later growth beneath it; growth would show as a rising staircase in the
// VmRSS by tenth of the run. Checks that each run's frames.csv has one row per frame and its
// summary.json says complete. Prints the machine and the numbers; the ratios are reported, not
// asserted (exit 0 unless a run or a check fails).

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "bench/machine.h"
#include "framework/util/errors.h"
#include "framework/util/time_format.h"

extern char** environ;

namespace hemiface::bench {
namespace fs = std::filesystem;
namespace {

constexpr const char* kUsage = "usage: hemiface_long_input_memory_bench [--hemiface PATH] [--work DIR] [--minutes N]";
constexpr const char* kPhoto = "/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg";
constexpr int kFps = 25;
constexpr int kFramesPerMinute = 60 * kFps;
// The bar: peak RSS of the long run within +10% of the 1-minute run's.
constexpr double kAllowedGrowth = 1.10;
constexpr auto kRssSamplePeriod = std::chrono::milliseconds(50);

// 15 s of expressions, four times: every expression on one side, a symmetric smile, and a pan
// there and back, so that the minute ends where it began and the loops join without a jump.
constexpr const char* kOneMinuteScript =
    "# hemiface_long_input_memory_bench: 60 s, a 15 s block of expressions played four times\n"
    "fps 25\n"
    "1.0 neutral\n2.0 smile side=both\n2.0 smile side=left\n2.0 smile side=right\n2.0 brow side=left\n"
    "2.0 eye_close side=right\n2.0 mouth_pull side=left\n1.0 pan dx=30 dy=10\n1.0 pan dx=-30 dy=-10\n"
    "1.0 neutral\n2.0 smile side=both\n2.0 smile side=left\n2.0 smile side=right\n2.0 brow side=left\n"
    "2.0 eye_close side=right\n2.0 mouth_pull side=left\n1.0 pan dx=30 dy=10\n1.0 pan dx=-30 dy=-10\n"
    "1.0 neutral\n2.0 smile side=both\n2.0 smile side=left\n2.0 smile side=right\n2.0 brow side=left\n"
    "2.0 eye_close side=right\n2.0 mouth_pull side=left\n1.0 pan dx=30 dy=10\n1.0 pan dx=-30 dy=-10\n"
    "1.0 neutral\n2.0 smile side=both\n2.0 smile side=left\n2.0 smile side=right\n2.0 brow side=left\n"
    "2.0 eye_close side=right\n2.0 mouth_pull side=left\n1.0 pan dx=30 dy=10\n1.0 pan dx=-30 dy=-10\n";

// scripts/make_demo_video.sh's camera motion (periods of 4, 5 and 10 s, so a minute loops
// seamlessly) applied to the phantom: the 512x600 photo on a 1280x720 grey canvas, rolled by
// up to 7 degrees, a moving 640x360 window around the face.
constexpr const char* kCameraFilter =
    "[0:v]pad=1280:720:384:60:color=0x808080,rotate=a='0.12*sin(2*PI*t/5)':fillcolor=0x808080,"
    "zoompan=z='2.0+0.35*sin(2*PI*on/250)':x='657-iw/zoom/2+50*sin(2*PI*on/125)':"
    "y='300-ih/zoom/2+15*cos(2*PI*on/100)':d=1:s=640x360:fps=25,format=yuv420p";

struct Arguments {
  std::string hemiface;
  std::string work = (fs::temp_directory_path() / "hemiface_long_input_memory_bench").string();
  int minutes = 20;
  bool help = false;
};

// The hemiface executable of the same build: CMake passes its path.
std::string DefaultHemiface() {
#ifdef HEMIFACE_BINARY
  return HEMIFACE_BINARY;
#else
  return (fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "cli" / "hemiface").string();
#endif
}

Arguments ParseArguments(int argc, char** argv) {
  Arguments args;
  args.hemiface = DefaultHemiface();
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      args.help = true;
      return args;
    }
    if (arg != "--hemiface" && arg != "--work" && arg != "--minutes")
      throw Error(ErrorKind::kUsage, "unknown argument '" + arg + "'; " + kUsage);
    if (i + 1 == argc) throw Error(ErrorKind::kUsage, arg + " needs a value; " + kUsage);
    const std::string value = argv[++i];
    if (arg == "--hemiface") {
      args.hemiface = value;
    } else if (arg == "--work") {
      args.work = value;
    } else {
      size_t used = 0;
      try {
        args.minutes = std::stoi(value, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != value.size() || args.minutes < 2)
        throw Error(ErrorKind::kUsage, "--minutes must be a whole number >= 2, got '" + value + "'");
    }
  }
  return args;
}

struct ChildRun {
  int exit_code = -1;  // the exit status, or 128 + signal
  double wall_s = 0;
  long max_rss_kib = 0;  // wait4's ru_maxrss
  // VmRSS from /proc/PID/status every kRssSamplePeriod: (seconds since start, KiB).
  std::vector<std::pair<double, long>> rss_samples;
};

long VmRssKib(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

// Runs argv[0] (looked up in PATH) with stdout and stderr to `log_path` and waits for it.
ChildRun RunChild(const std::vector<std::string>& argv, const std::string& log_path) {
  std::vector<char*> c_argv;
  for (const std::string& a : argv) c_argv.push_back(const_cast<char*>(a.c_str()));
  c_argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  const auto start = std::chrono::steady_clock::now();
  const int spawn_error = posix_spawnp(&pid, c_argv[0], &actions, nullptr, c_argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawn_error != 0)
    throw Error(ErrorKind::kInput, "cannot run '" + argv[0] + "': " + std::strerror(spawn_error));

  ChildRun run;
  auto seconds_since_start = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  int status = 0;
  rusage usage{};
  for (;;) {
    const pid_t done = wait4(pid, &status, WNOHANG, &usage);
    if (done == pid) break;
    if (done < 0) throw Error(ErrorKind::kInput, "wait4 for '" + argv[0] + "' failed: " + std::strerror(errno));
    const long rss = VmRssKib(pid);
    if (rss >= 0) run.rss_samples.emplace_back(seconds_since_start(), rss);
    std::this_thread::sleep_for(kRssSamplePeriod);
  }
  run.wall_s = seconds_since_start();
  run.max_rss_kib = usage.ru_maxrss;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return run;
}

std::string LastLines(const std::string& path, size_t count) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::string text;
  for (size_t i = lines.size() > count ? lines.size() - count : 0; i < lines.size(); ++i) text += "  " + lines[i] + "\n";
  return text;
}

void RunOrThrow(const std::vector<std::string>& argv, const std::string& log_path) {
  const ChildRun run = RunChild(argv, log_path);
  if (run.exit_code != 0)
    throw Error(ErrorKind::kOutput, "'" + argv[0] + "' exited with " + std::to_string(run.exit_code) + "; the end of " +
                                        log_path + ":\n" + LastLines(log_path, 10));
}

// The number of video packets (= frames for these files) as ffprobe counts them, or -1.
long CountFrames(const std::string& video, const std::string& scratch) {
  if (!fs::exists(video)) return -1;
  const std::string out = scratch + "/ffprobe.txt";
  const ChildRun run = RunChild({"ffprobe", "-v", "error", "-select_streams", "v:0", "-count_packets", "-show_entries",
                                 "stream=nb_read_packets", "-of", "csv=p=0", video},
                                out);
  std::ifstream in(out);
  long frames = -1;
  if (run.exit_code != 0 || !(in >> frames)) return -1;
  return frames;
}

// The 1-minute video, and `minutes` of it looped; either is kept if it has the right frame count.
void MakeVideos(const Arguments& args, const std::string& one_minute, const std::string& long_video) {
  const std::string logs = args.work + "/logs";
  fs::create_directories(logs);
  if (CountFrames(one_minute, logs) != kFramesPerMinute) {
    std::cout << "generating " << one_minute << " (hemiface phantom, then ffmpeg) ..." << std::endl;
    const std::string script = args.work + "/one_minute.script";
    std::ofstream(script) << kOneMinuteScript;
    const std::string phantom = args.work + "/phantom";
    RunOrThrow({args.hemiface, "phantom", "--script", script, "--image", kPhoto, "--out", phantom, "--overwrite"},
               logs + "/phantom.log");
    const std::string part = one_minute + ".part.mkv";
    RunOrThrow({"ffmpeg", "-y", "-loglevel", "error", "-i", phantom + "/video.avi", "-filter_complex", kCameraFilter,
                "-frames:v", std::to_string(kFramesPerMinute), "-c:v", "libx264", "-preset", "veryfast", "-crf", "18", part},
               logs + "/encode.log");
    fs::rename(part, one_minute);
    fs::remove_all(phantom);  // lossless and large; the encoded minute is all the runs need
    fs::remove(long_video);
  }
  const long long_frames = static_cast<long>(args.minutes) * kFramesPerMinute;
  if (CountFrames(long_video, logs) != long_frames) {
    std::cout << "generating " << long_video << " (the minute looped " << args.minutes << " times, no re-encode) ..."
              << std::endl;
    const std::string part = long_video + ".part.mkv";
    RunOrThrow({"ffmpeg", "-y", "-loglevel", "error", "-stream_loop", std::to_string(args.minutes - 1), "-i", one_minute,
                "-c", "copy", part},
               logs + "/loop.log");
    fs::rename(part, long_video);
  }
  for (const auto& [video, expected] : {std::pair{one_minute, static_cast<long>(kFramesPerMinute)}, {long_video, long_frames}}) {
    const long frames = CountFrames(video, logs);
    if (frames != expected)
      throw Error(ErrorKind::kData, "'" + video + "' has " + std::to_string(frames) + " frames, expected " +
                                        std::to_string(expected));
  }
}

struct MeasureRunResult {
  std::string label;
  long frames = 0;  // in the video
  ChildRun run;
  long csv_rows = 0, csv_success = 0;
  std::string status;
  double reported_fps = 0;
};

// frames.csv's data rows and how many of them have success = 1 (the third field).
void CountCsvRows(const std::string& path, long* rows, long* success) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorKind::kInput, "cannot read '" + path + "'");
  std::string line;
  std::getline(in, line);  // header
  *rows = *success = 0;
  while (std::getline(in, line)) {
    ++*rows;
    const size_t first = line.find(',');
    const size_t second = first == std::string::npos ? first : line.find(',', first + 1);
    if (second != std::string::npos && line.compare(second + 1, 2, "1,") == 0) ++*success;
  }
}

MeasureRunResult MeasureVideo(const Arguments& args, const std::string& label, const std::string& video, long frames) {
  MeasureRunResult result;
  result.label = label;
  result.frames = frames;
  const std::string out = args.work + "/runs/" + label;
  fs::create_directories(out);
  const std::string log = args.work + "/logs/measure_" + label + ".log";
  std::cout << "running hemiface measure on the " << label << " video (" << frames << " frames) ..." << std::endl;
  result.run = RunChild({args.hemiface, "measure", video, "--out", out, "-m", "all", "--no-report", "--quiet", "--overwrite"}, log);
  if (result.run.exit_code != 0)
    throw Error(ErrorKind::kOutput, "hemiface measure on '" + video + "' exited with " + std::to_string(result.run.exit_code) +
                                        "; the end of " + log + ":\n" + LastLines(log, 10));
  CountCsvRows(out + "/frames.csv", &result.csv_rows, &result.csv_success);
  std::ifstream summary_file(out + "/summary.json");
  const nlohmann::json summary = nlohmann::json::parse(summary_file);
  result.status = summary.value("status", "missing");
  result.reported_fps = summary.value("fps", 0.0);
  return result;
}

std::string MiB(long kib) { return Fixed(kib / 1024.0, 1); }

// The largest VmRSS sample in each tenth of the run: flat memory gives ten equal numbers after
// start-up, a leak a rising staircase.
// The largest VmRSS sample in the last tenth of the run: the memory of steady-state processing.
// The peak RSS can come from start-up (model loading) and then hide later growth under it.
long LateRssKib(const ChildRun& run) {
  long late = -1;
  for (const auto& [t, kib] : run.rss_samples)
    if (t >= 0.9 * run.wall_s) late = std::max(late, kib);
  return late;
}

std::string RssByTenth(const ChildRun& run) {
  std::vector<long> peak(10, -1);
  for (const auto& [t, kib] : run.rss_samples) {
    const size_t tenth = std::min<size_t>(9, static_cast<size_t>(10 * t / run.wall_s));
    peak[tenth] = std::max(peak[tenth], kib);
  }
  std::string text;
  for (long kib : peak) text += (text.empty() ? "" : " ") + (kib < 0 ? std::string("-") : MiB(kib));
  return text;
}

int Run(const Arguments& args) {
  if (args.help) {
    std::cout << kUsage << "\n\n"
                 "Peak RSS of 'hemiface measure VIDEO -m all --no-report --quiet' (dlib tracker) on a generated\n"
                 "1-minute video and on N minutes of it (default 20), and their ratio (issue 7: within +10%).\n"
                 "--hemiface PATH  the hemiface binary (default: the one of this build)\n"
                 "--work DIR       videos, results and logs (default: $TMPDIR/hemiface_long_input_memory_bench);\n"
                 "                 videos with the right frame count are reused\n";
    return 0;
  }
  if (!fs::is_regular_file(args.hemiface))
    throw Error(ErrorKind::kInput, "no hemiface binary at '" + args.hemiface + "' (build the 'hemiface' target or pass --hemiface)");
  fs::create_directories(args.work);
  const std::string one_minute = args.work + "/one_minute.mkv";
  const std::string long_video = args.work + "/" + std::to_string(args.minutes) + "_minutes.mkv";
  MakeVideos(args, one_minute, long_video);

  const long long_frames = static_cast<long>(args.minutes) * kFramesPerMinute;
  const MeasureRunResult short_run = MeasureVideo(args, "1min", one_minute, kFramesPerMinute);
  const MeasureRunResult long_run = MeasureVideo(args, std::to_string(args.minutes) + "min", long_video, long_frames);

  std::cout << "\nhemiface_long_input_memory_bench (issue 7: peak RSS flat over a long input)\n"
            << "date: " << NowIso8601() << "\n"
            << "cpu: " << CpuModel() << "\n"
            << "nproc: " << UsableCpus() << "\n"
            << "hemiface: " << args.hemiface << "\n"
            << "command: hemiface measure VIDEO --out DIR -m all --no-report --quiet (tracker dlib, the default)\n"
            << "videos: 640x360, 25 fps, H.264; hemiface phantom expressions of " << kPhoto
            << " with pan/zoom/roll; the long one is the 1-minute file looped\n";
  bool checks_pass = true;
  for (const MeasureRunResult* r : {&short_run, &long_run}) {
    const bool rows_ok = r->csv_rows == r->frames;
    const bool status_ok = r->status == "complete";
    checks_pass = checks_pass && rows_ok && status_ok;
    std::cout << r->label << ": frames " << r->frames << ", wall " << Fixed(r->run.wall_s, 1) << " s, "
              << Fixed(r->frames / r->run.wall_s, 0) << " fps (summary.json: " << Fixed(r->reported_fps, 0)
              << "), peak RSS " << MiB(r->run.max_rss_kib) << " MiB\n"
              << "  frames.csv: " << r->csv_rows << " rows + header (" << (rows_ok ? "= frames" : "MISMATCH") << "), "
              << r->csv_success << " tracked; summary.json status: " << r->status << (status_ok ? "" : " (NOT complete)")
              << "\n"
              << "  VmRSS MiB, peak in each tenth of the run: " << RssByTenth(r->run) << "\n"
              << "  VmRSS in the last tenth (steady state): " << MiB(LateRssKib(r->run)) << " MiB\n";
  }
  const double ratio = static_cast<double>(long_run.run.max_rss_kib) / short_run.run.max_rss_kib;
  const double late_ratio = static_cast<double>(LateRssKib(long_run.run)) / LateRssKib(short_run.run);
  std::cout << "peak RSS " << long_run.label << " / 1min: " << Fixed(ratio, 3) << " ("
            << (ratio <= kAllowedGrowth ? "within" : "NOT within") << " +10%)\n"
            << "steady-state VmRSS " << long_run.label << " / 1min: " << Fixed(late_ratio, 3) << " ("
            << (late_ratio <= kAllowedGrowth ? "within" : "NOT within") << " +10%)\n";
  return checks_pass ? 0 : 1;
}

}  // namespace
}  // namespace hemiface::bench

int main(int argc, char** argv) {
  try {
    return hemiface::bench::Run(hemiface::bench::ParseArguments(argc, argv));
  } catch (const hemiface::Error& e) {
    std::cerr << "hemiface_long_input_memory_bench: " << e.what() << "\n";
    return hemiface::ExitCode(e.kind());
  } catch (const std::exception& e) {
    std::cerr << "hemiface_long_input_memory_bench: internal error: " << e.what() << "\n";
    return 1;
  }
}
