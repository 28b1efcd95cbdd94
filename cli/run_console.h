#pragma once
// What a run shows on the console: the progress line, the interrupts that stop it, and its
// printed outcome and summary (measure, compare, batch).

#include <atomic>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "framework/pipeline/pipeline.h"

namespace hemiface::cli {

// Progress on stderr: one updating line on a terminal, a line every 5 s otherwise.
class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool enabled);
  void operator()(const PipelineProgress& p);
  void Finish();

 private:
  bool enabled_, tty_;
  bool printed_ = false;
  double last_line_s_ = -1e9;
};

// While it lives, SIGINT and SIGTERM set flag() (the pipeline stops after the frame at hand)
// instead of killing the process.
class StopOnInterrupt {
 public:
  StopOnInterrupt();
  ~StopOnInterrupt();
  StopOnInterrupt(const StopOnInterrupt&) = delete;
  StopOnInterrupt& operator=(const StopOnInterrupt&) = delete;
  const std::atomic<bool>* flag() const;
};

// A finished run's outcome from its summary: 0 when complete with faces; otherwise one line
// on stderr and kExitInterrupted, kExitTruncated or kExitNoFace (framework/util/errors.h).
int RunOutcome(const nlohmann::json& summary, const std::string& out, std::ostream& err = std::cerr);

// The summary on stdout: frames, each value column's statistics, the relations.
void PrintSummary(const nlohmann::json& summary, const std::string& out, std::ostream& os = std::cout);

}  // namespace hemiface::cli
