// The console of a run (see run_console.h).

#include "cli/run_console.h"

#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "framework/util/errors.h"

namespace hemiface::cli {
namespace fs = std::filesystem;

ProgressPrinter::ProgressPrinter(bool enabled) : enabled_(enabled), tty_(isatty(STDERR_FILENO) != 0) {}

void ProgressPrinter::operator()(const PipelineProgress& p) {
  if (!enabled_) return;
  if (!tty_ && p.elapsed_s - last_line_s_ < 5.0 && p.frames_done != p.frames_expected) return;
  last_line_s_ = p.elapsed_s;
  const double fps = p.elapsed_s > 0 ? static_cast<double>(p.frames_done) / p.elapsed_s : 0;
  std::string line = "frames " + std::to_string(p.frames_done);
  char buffer[96];
  if (p.frames_expected > 0) {
    const double eta = fps > 0 ? static_cast<double>(p.frames_expected - p.frames_done) / fps : 0;
    std::snprintf(buffer, sizeof(buffer), "/%lld (%.0f%%)  %.1f fps  ETA %.0f s", static_cast<long long>(p.frames_expected),
                  100.0 * static_cast<double>(p.frames_done) / static_cast<double>(p.frames_expected), fps, std::max(0.0, eta));
  } else {
    std::snprintf(buffer, sizeof(buffer), "  %.1f fps", fps);
  }
  line += buffer;
  std::cerr << (tty_ ? "\r" : "") << line << (tty_ ? "   " : "\n") << std::flush;
  printed_ = true;
}

void ProgressPrinter::Finish() {
  if (enabled_ && tty_ && printed_) std::cerr << "\n";
}

namespace {

std::atomic<bool> g_stop_requested{false};

void OnInterrupt(int) { g_stop_requested.store(true); }

}  // namespace

StopOnInterrupt::StopOnInterrupt() {
  g_stop_requested.store(false);
  std::signal(SIGINT, OnInterrupt);
  std::signal(SIGTERM, OnInterrupt);
}

StopOnInterrupt::~StopOnInterrupt() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

const std::atomic<bool>* StopOnInterrupt::flag() const { return &g_stop_requested; }

int RunOutcome(const nlohmann::json& summary, const std::string& out, std::ostream& err) {
  const std::string status = summary.value("status", "");
  const int64_t total = summary["frames"]["total"].get<int64_t>();
  if (status == "interrupted") {
    err << "hemiface: interrupted after " << total << " frames; results so far are in '" << out
              << "' (continue with --resume)\n";
    return kExitInterrupted;
  }
  if (status == "truncated") {
    err << "hemiface: " << summary["frames"]["note"].get<std::string>() << "; results cover frames 0-" << total - 1
              << " in '" << out << "'\n";
    return kExitTruncated;
  }
  if (total > 0 && summary["frames"]["success"].get<int64_t>() == 0) {
    err << "hemiface: no face was found in any of the " << total << " frames; frames.csv in '" << out
              << "' gives each frame's reason\n";
    return kExitNoFace;
  }
  return 0;
}

void PrintSummary(const nlohmann::json& summary, const std::string& out, std::ostream& os) {
  const auto& frames = summary["frames"];
  char line[200];
  std::snprintf(line, sizeof(line), "frames:  %lld (%lld tracked, %lld without a face), %.1f fps",
                static_cast<long long>(frames["total"].get<int64_t>()), static_cast<long long>(frames["success"].get<int64_t>()),
                static_cast<long long>(frames["failed"].get<int64_t>()), summary["fps"].get<double>());
  os << "input:   " << summary["input"]["path"].get<std::string>() << "\n"
            << "tracker: " << summary["tracker"]["name"].get<std::string>() << "\n"
            << line << "\n";
  for (const auto& measure : summary["measures"]) {
    for (const auto& column_name : measure["columns"]) {
      const std::string column = column_name.get<std::string>();
      const auto& stats = summary["statistics"][column];
      if (!stats.contains("mean")) {
        os << "  " << column << ": no value\n";
        continue;
      }
      std::snprintf(line, sizeof(line), "  %-24s mean %.4f  median %.4f  p95 %.4f  max %.4f (frame %lld)", column.c_str(),
                    stats["mean"].get<double>(), stats["median"].get<double>(), stats["p95"].get<double>(),
                    stats["max"].get<double>(), static_cast<long long>(stats["frame_of_max"].get<int64_t>()));
      os << line << "\n";
    }
  }
  for (const auto& [name, relation] : summary["relations"].items()) {
    os << "  " << name << ": "
              << (relation["value"].is_null() ? std::string("undefined") : std::to_string(relation["value"].get<double>()))
              << " (" << relation["frames"] << " frames)\n";
  }
  os << "results: " << (fs::path(out) / "frames.csv").string() << "\n"
            << "         " << (fs::path(out) / "summary.json").string() << "\n";
}

}  // namespace hemiface::cli
