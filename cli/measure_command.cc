// `hemiface measure INPUT --out DIR`: per-frame landmarks and measures of one input.

#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>

#include "cli/commands.h"
#include "cli/measure_options.h"
#include "cli/measure_run.h"
#include "cli/option_parsing.h"
#include "cli/overlay.h"
#include "cli/report.h"
#include "cli/run_console.h"
#include "framework/errors.h"

namespace hemiface::cli {
namespace fs = std::filesystem;

namespace {

// HEMIFACE_PIPELINE_THREADS=1 runs every step of a frame in one thread, as before the
// pipeline had two stages (for benchmarks; the results are the same); unset or 2: two stages.
PipelineThreads PipelineThreadsFromEnvironment() {
  const char* value = std::getenv("HEMIFACE_PIPELINE_THREADS");
  if (!value || std::string(value).empty() || std::string(value) == "2") return PipelineThreads::kTwoStages;
  if (std::string(value) == "1") return PipelineThreads::kOne;
  throw Error(ErrorKind::kUsage, "HEMIFACE_PIPELINE_THREADS must be 1 or 2, got '" + std::string(value) + "'");
}

}  // namespace

int RunMeasure(const std::vector<std::string>& args) { return MeasureVideo(args, MeasureVideoContext()); }

int MeasureVideo(const std::vector<std::string>& args, const MeasureVideoContext& context) {
  std::ostream& out = *context.out;
  std::ostream& err = *context.err;
  MeasureSettings s;
  MeasureCommandSettings c;
  const po::options_description general = MeasureCommandOptions(&s, &c);
  po::variables_map vm;
  const po::options_description options = ParseRunCommand("measure", general, &s, /*model_option=*/true, args, &vm);
  if (vm.count("help")) {
    out << "usage: hemiface measure INPUT --out DIR [options]\n\n"
                 "Tracks the face in every frame of INPUT and writes per-frame landmarks and asymmetry\n"
                 "measures to DIR/frames.csv, statistics and the full configuration to DIR/summary.json.\n"
              << options << "\n";
    return 0;
  }
  if (s.input.empty()) throw Error(ErrorKind::kUsage, "missing INPUT (see 'hemiface measure --help')");
  if (s.out.empty()) throw Error(ErrorKind::kUsage, "missing --out DIR (see 'hemiface measure --help')");
  if (c.resume && s.overwrite) throw Error(ErrorKind::kUsage, "--resume and --overwrite exclude each other");
  if (!(c.checkpoint_interval_s > 0) || !std::isfinite(c.checkpoint_interval_s))
    throw Error(ErrorKind::kUsage, "--checkpoint-interval must be a number of seconds > 0");
  if (c.resume && !c.overlay_path.empty())
    throw Error(ErrorKind::kUsage, "--overlay cannot be resumed; run measure --overlay again without --resume");

  TrackerRegistry trackers("tracker");
  RegisterBuiltinTrackers(&trackers);
  MeasureRegistry measures("measure");
  RegisterBuiltinMeasures(&measures);
  if (context.register_measures) context.register_measures(&measures);

  trackers.Get(s.tracker);
  const std::vector<std::string> measure_names = ResolveMeasureNames(s, measures);
  CheckOptionConflicts(vm, {s.tracker}, measure_names);
  ShareDetectionOptions(&s);

  VideoSourceOptions source_options;
  source_options.stills = s.stills;
  source_options.folder_fps = s.folder_fps;
  std::string error;
  if (!source_options.Check(&error)) throw Error(ErrorKind::kUsage, "--fps: " + error);
  const bool landmark_only = s.tracker == "replay" && s.tracker_config.replay.landmarks_path.empty();
  if (landmark_only) {
    const std::string extension = fs::path(s.input).extension().string();
    if (!fs::is_directory(s.input) && extension != ".csv" && extension != ".CSV")
      throw Error(ErrorKind::kUsage, "with --tracker replay, INPUT '" + s.input +
                                         "' must be a landmark .csv or .pts folder; to replay over a video, give the "
                                         "landmarks with --landmarks FILE");
    s.tracker_config.replay.landmarks_path = s.input;
  }

  // Validate and open everything before touching the output folder.
  auto open_source = [&]() -> std::unique_ptr<VideoSource> {
    if (landmark_only) return CreateLandmarkOnlySource(s.input, ReadReplayTimestamps(s.input));
    return OpenVideoSource(s.input, source_options);
  };
  const PipelineThreads threads = PipelineThreadsFromEnvironment();
  std::unique_ptr<VideoSource> source = CreatePrefetchingSource(open_source());
  MeasureRun measure_run(s, s.tracker, measure_names, s.out, trackers, measures, open_source, source->info(), "measure",
                         OptionsToJson(options, vm));
  if (!c.overlay_path.empty()) {
    const fs::path parent = fs::absolute(c.overlay_path).parent_path();
    if (!fs::is_directory(parent)) throw Error(ErrorKind::kOutput, "--overlay: folder '" + parent.string() + "' does not exist");
    if (landmark_only) throw Error(ErrorKind::kUsage, "--overlay needs images; this input has landmarks only");
  }
  if (c.resume) {
    const int64_t done = measure_run.Resume();
    if (!s.quiet)
      err << "resuming after frame " << done - 1 << " (" << done << " frames done)"
          << (measure_run.exact() ? ", from its checkpoint" : ", not exactly: " + measure_run.inexact_why()) << "\n";
    source = measure_run.SkipDone(std::move(source));
  } else {
    measure_run.Start();
  }
  ProgressPrinter progress(!s.quiet);
  PipelineCallbacks callbacks;
  callbacks.progress = [&](const PipelineProgress& p) {
    progress(p);
    if (context.progress) context.progress(p);
  };
  callbacks.checkpoint = [&measure_run](const Frame&, const std::string& tracker_state, const PipelineStats& so_far) {
    measure_run.Checkpoint(tracker_state, so_far);
  };
  callbacks.checkpoint_interval_s = c.checkpoint_interval_s;
  PipelineLane lane = measure_run.Lane();
  std::vector<std::vector<std::string>> columns;
  for (const Measure* m : lane.measures) columns.push_back(m->ColumnNames());
  std::unique_ptr<OverlayWriter> overlay;
  if (!c.overlay_path.empty()) {
    overlay = std::make_unique<OverlayWriter>(c.overlay_path, source->info().fps, measure_run.tracker().scheme(), columns);
    lane.sinks.push_back(overlay.get());
  }
  if (context.add_sink)
    if (FrameSink* sink = context.add_sink(measure_run.tracker().scheme(), columns)) lane.sinks.push_back(sink);
  // The report's thumbnails, kept as the frames go by instead of decoded again after.
  std::unique_ptr<ThumbnailKeeper> keeper;
  if (!c.no_report) {
    keeper = std::make_unique<ThumbnailKeeper>(columns, PeakGap(source->info().fps));
    lane.sinks.push_back(keeper.get());
  }
  nlohmann::json summary;
  try {
    std::optional<StopOnInterrupt> own_stop;
    if (context.stop) {
      callbacks.stop_requested = context.stop;
    } else {
      own_stop.emplace();
      callbacks.stop_requested = own_stop->flag();
    }
    const PipelineStats stats = RunPipeline(*source, *lane.tracker, lane.measures, lane.sinks, callbacks, lane.pose, threads);
    progress.Finish();
    summary = measure_run.Finish(stats);
    if (overlay) overlay->Close();
  } catch (const Error& e) {
    progress.Finish();
    measure_run.Fail(e.what());
    throw;
  }
  PrintSummary(summary, s.out, out);
  if (overlay) out << "overlay: " << c.overlay_path << " (" << overlay->frames_written() << " frames)\n";
  const int outcome = RunOutcome(summary, s.out, err);
  if (!c.no_report && (outcome == 0 || outcome == kExitTruncated)) {
    std::function<void()> write_report = [folder = s.out, kept = std::shared_ptr<ThumbnailKeeper>(std::move(keeper)), out = &out,
                                          err = &err]() {
      const ReportResult report = WriteReport(folder, kept.get());
      PrintReport(report, std::to_string(report.plots.size()) + " plots, " + std::to_string(report.thumbnails.size()) + " thumbnails",
                  *out, *err);
    };
    if (context.defer_report) context.defer_report(std::move(write_report));
    else write_report();
  }
  return outcome;
}

std::unique_ptr<Tracker> CreateTrackerFromArgs(const std::vector<std::string>& args) {
  MeasureSettings s;
  po::options_description options;
  po::options_description general("General");
  general.add_options()("tracker,t", po::value(&s.tracker)->default_value("dlib"), "tracker (see 'hemiface list')");
  options.add(general).add(TrackerAndMeasureOptions(&s, /*model_option=*/true));
  po::variables_map vm;
  ParseStrict("measure", args, options, po::positional_options_description(), &vm);
  TrackerRegistry trackers("tracker");
  RegisterBuiltinTrackers(&trackers);
  const TrackerRegistry::Entry& entry = trackers.Get(s.tracker);
  CheckOptionConflicts(vm, {s.tracker}, {});
  ShareDetectionOptions(&s);
  return entry.create(s.tracker_config);
}

}  // namespace hemiface::cli
