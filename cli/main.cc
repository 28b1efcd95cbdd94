// The `hemiface` executable: dispatches to subcommands and turns errors into one line on
// stderr and a distinct exit code.

#include <malloc.h>

#include <csignal>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "framework/util/errors.h"
#include "framework/util/version.h"

namespace {

constexpr const char* kUsage =
    "usage: hemiface COMMAND [options]\n"
    "\n"
    "commands:\n"
    "  measure INPUT --out DIR   per-frame landmarks and facial asymmetry of a video or image folder\n"
    "  batch MANIFEST.csv --out DIR [--jobs N]\n"
    "                            a study: every video of a manifest, N at a time, and the study's tables\n"
    "  compare INPUT --trackers dlib,aam,... --out DIR\n"
    "                            every tracker on the same frames, and how well they agree\n"
    "  report DIR                plots, thumbnails and report.html of a measure folder, rebuilt\n"
    "  eval --tracker T --images DIR --out OUT\n"
    "                            landmark accuracy (NME) on photos with .pts ground truth\n"
    "  phantom --out DIR         a validation video from a face photo, with known, injected asymmetry\n"
    "  select-frames VIDEO --count N --out DIR [--annotate dlib]\n"
    "                            keyframes for a person-specific model, optionally annotated\n"
    "  annotate DIR [--port P]   review and correct the .pts landmarks of DIR in a local web page\n"
    "  train --tracker aam|asm|dlib --images DIR --out MODEL\n"
    "                            a model from images with .pts landmarks\n"
    "  list                      available trackers and measures\n"
    "\n"
    "'hemiface COMMAND --help' shows a command's options; 'hemiface --version' the version.\n"
    "exit codes: 0 ok, 2 usage, 3 unreadable input, 4 model problem, 5 output not writable,\n"
    "            6 invalid input data, 7 input cut short (results partial), 8 no face in any frame,\n"
    "            9 some batch rows failed, 130 interrupted (resumable), 1 internal error\n";

}  // namespace

int main(int argc, char** argv) {
  // FFmpeg's own log lines would break the one-line error contract; hemiface reports decode
  // problems itself. A user can still set OPENCV_FFMPEG_LOGLEVEL to debug a file.
  setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", /*overwrite=*/0);
  // A file-size limit (ulimit -f) then fails the write, which is reported, instead of
  // killing the process.
  std::signal(SIGXFSZ, SIG_IGN);
  // Video frames (360 KB to 25 MB each, one allocated and freed a frame, in several threads)
  // come from malloc's heaps, which keep what is freed. With glibc's defaults, frames above
  // its moving mmap threshold were each mapped, faulted in page by page and unmapped, and the
  // heaps trimmed and faulted in again: 18,000-37,000 page faults against 11,000 on
  // webcam_move looped 3x, and 6-9% of its time (docs/speed.md, "Memory allocation").
  // 32 MB is the largest threshold glibc takes.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::cout << kUsage;
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "--version") {
    std::cout << "hemiface " << hemiface::kVersion << "\n";
    return 0;
  }
  const std::string command = args[0];
  args.erase(args.begin());
  try {
    if (command == "measure") return hemiface::cli::RunMeasure(args);
    if (command == "batch") return hemiface::cli::RunBatch(args);
    if (command == "compare") return hemiface::cli::RunCompare(args);
    if (command == "report") return hemiface::cli::RunReport(args);
    if (command == "eval") return hemiface::cli::RunEval(args);
    if (command == "phantom") return hemiface::cli::RunPhantom(args);
    if (command == "select-frames") return hemiface::cli::RunSelectFrames(args);
    if (command == "annotate") return hemiface::cli::RunAnnotate(args);
    if (command == "train") return hemiface::cli::RunTrain(args);
    if (command == "list") return hemiface::cli::RunList(args);
    throw hemiface::Error(hemiface::ErrorKind::kUsage, "unknown command '" + command + "'; known: annotate, batch, compare, eval, list, measure, phantom, report, select-frames, train");
  } catch (const hemiface::Error& e) {
    std::cerr << "hemiface: " << e.what() << "\n";
    return hemiface::ExitCode(e.kind());
  } catch (const std::exception& e) {
    std::cerr << "hemiface: internal error: " << e.what() << "\n";
    return 1;
  }
}
