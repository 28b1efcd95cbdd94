#pragma once
// `hemiface measure` as a library call: the one code path for a video that the CLI, `batch`,
// the Python module and programs built against the installed package run. The arguments are
// the command line's (after "measure"); only cli/ parses them, so this header needs no Boost.

#include <atomic>
#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "framework/core/tracker.h"
#include "framework/geometry/landmark_scheme.h"
#include "framework/pipeline/pipeline.h"
#include "measures/builtin_measures.h"

namespace hemiface::cli {

// Where `measure` of one video writes its lines, how it is stopped, and what a caller adds.
// Defaults: the terminal, its own SIGINT/SIGTERM handler, the built-in measures only.
struct MeasureVideoContext {
  std::ostream* out = &std::cout;
  std::ostream* err = &std::cerr;
  // When given, the run stops after the frame at hand once it is true, and no signal handler
  // is installed (batch: the study's flag; Python: Ctrl-C seen by the interpreter).
  const std::atomic<bool>* stop = nullptr;
  // Called with the pipeline's progress from the pipeline's calling thread, besides the
  // ProgressPrinter that --quiet silences.
  std::function<void(const PipelineProgress&)> progress;
  // Adds measures beside the built-ins before --measure is resolved (a program's own Measure
  // subclass); their columns go into frames.csv and summary.json like a built-in's.
  std::function<void(MeasureRegistry*)> register_measures;
  // Called once the run's columns are known, before the first frame: the tracker's scheme and
  // the ColumnNames() of each measure in the order a sink receives their results (the pose
  // step's columns first when it is on). A sink it returns (owned by the caller; null for none)
  // sees every frame after frames.csv and the statistics.
  std::function<FrameSink*(const LandmarkScheme& scheme, const std::vector<std::vector<std::string>>& columns)> add_sink;
  // When given, the run's report (plots, thumbnails, report.html) is not written before
  // MeasureVideo returns but handed to it as a task, which the caller runs once, after
  // MeasureVideo has returned and while `out` and `err` still exist (batch: while its next row
  // is tracked, so that gnuplot's drawing does not hold the study up). The task throws as
  // WriteReport does.
  std::function<void(std::function<void()> write_report)> defer_report;
};

// `hemiface measure ARGS` with `context`: returns the exit code (0, or kExitTruncated,
// kExitNoFace, kExitInterrupted with one line on *context.err); throws Error for bad options,
// inputs, models and outputs, with the message the CLI prints.
int MeasureVideo(const std::vector<std::string>& args, const MeasureVideoContext& context);

// A tracker configured as `hemiface measure` configures it from ARGS: --tracker (default dlib)
// and that tracker's options (--model, --face, --detect-upsample, ...). Error(kUsage) for an
// unknown tracker, an unknown option or one of another tracker or of a measure; Error(kModel)
// when its model does not load.
std::unique_ptr<Tracker> CreateTrackerFromArgs(const std::vector<std::string>& args);

}  // namespace hemiface::cli
