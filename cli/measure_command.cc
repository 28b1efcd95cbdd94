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
#include "framework/util/errors.h"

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

// measure's own checks of its options, before anything is opened.
void CheckMeasureCommand(const MeasureSettings& s, const MeasureCommandSettings& c) {
  if (s.input.empty()) throw Error(ErrorKind::kUsage, "missing INPUT (see 'hemiface measure --help')");
  if (s.out.empty()) throw Error(ErrorKind::kUsage, "missing --out DIR (see 'hemiface measure --help')");
  if (c.resume && s.overwrite) throw Error(ErrorKind::kUsage, "--resume and --overwrite exclude each other");
  if (!(c.checkpoint_interval_s > 0) || !std::isfinite(c.checkpoint_interval_s))
    throw Error(ErrorKind::kUsage, "--checkpoint-interval must be a number of seconds > 0");
  if (c.resume && !c.overlay_path.empty())
    throw Error(ErrorKind::kUsage, "--overlay cannot be resumed; run measure --overlay again without --resume");
}

// INPUT as the run reads it: a video or an image folder, or (--tracker replay without
// --landmarks) the landmark file itself, which then goes to the replay tracker too.
struct MeasureInput {
  bool landmark_only = false;
  MeasureRun::SourceFactory open;
};

MeasureInput ResolveInput(MeasureSettings* s) {
  VideoSourceOptions source_options;
  source_options.stills = s->stills;
  source_options.folder_fps = s->folder_fps;
  std::string error;
  if (!source_options.Check(&error)) throw Error(ErrorKind::kUsage, "--fps: " + error);
  MeasureInput input;
  input.landmark_only = s->tracker == "replay" && s->tracker_config.replay.landmarks_path.empty();
  if (input.landmark_only) {
    if (!IsLandmarkInput(s->input))
      throw Error(ErrorKind::kUsage, "with --tracker replay, INPUT '" + s->input +
                                         "' must be a landmark .csv or .pts folder; to replay over a video, give the "
                                         "landmarks with --landmarks FILE");
    s->tracker_config.replay.landmarks_path = s->input;
  }
  input.open = [path = s->input, source_options, landmark_only = input.landmark_only]() -> std::unique_ptr<VideoSource> {
    if (landmark_only) return CreateLandmarkOnlySource(path, ReadReplayTimestamps(path));
    return OpenVideoSource(path, source_options);
  };
  return input;
}

void CheckOverlay(const MeasureCommandSettings& c, bool landmark_only) {
  if (c.overlay_path.empty()) return;
  const fs::path parent = fs::absolute(c.overlay_path).parent_path();
  if (!fs::is_directory(parent)) throw Error(ErrorKind::kOutput, "--overlay: folder '" + parent.string() + "' does not exist");
  if (landmark_only) throw Error(ErrorKind::kUsage, "--overlay needs images; this input has landmarks only");
}

// The sinks beside frames.csv and the statistics, added to `lane`: the overlay video, the
// caller's sink, and the report's thumbnails (kept as the frames go by instead of decoded
// again after).
struct ExtraSinks {
  std::unique_ptr<OverlayWriter> overlay;
  std::unique_ptr<ThumbnailKeeper> keeper;
};

ExtraSinks AddSinks(const MeasureCommandSettings& c, const MeasureVideoContext& context, const LandmarkScheme& scheme,
                    const VideoInfo& info, PipelineLane* lane) {
  std::vector<std::vector<std::string>> columns;
  for (const Measure* m : lane->measures) columns.push_back(m->ColumnNames());
  ExtraSinks sinks;
  if (!c.overlay_path.empty()) {
    sinks.overlay = std::make_unique<OverlayWriter>(c.overlay_path, info.fps, scheme, columns);
    lane->sinks.push_back(sinks.overlay.get());
  }
  if (context.add_sink)
    if (FrameSink* sink = context.add_sink(scheme, columns)) lane->sinks.push_back(sink);
  if (!c.no_report) {
    sinks.keeper = std::make_unique<ThumbnailKeeper>(columns, PeakGap(info.fps));
    lane->sinks.push_back(sinks.keeper.get());
  }
  return sinks;
}

// Runs `lane` over `source` in `threads` to the end or a stop (context.stop, else SIGINT or
// SIGTERM), with checkpoints every `checkpoint_interval_s`; returns the completed summary. On
// an Error the run's summary.json says it failed, and the error is thrown on.
nlohmann::json RunToTheEnd(MeasureRun& run, VideoSource& source, const PipelineLane& lane, OverlayWriter* overlay,
                           const MeasureVideoContext& context, double checkpoint_interval_s, bool quiet,
                           PipelineThreads threads) {
  ProgressPrinter progress(!quiet);
  PipelineCallbacks callbacks;
  callbacks.progress = [&](const PipelineProgress& p) {
    progress(p);
    if (context.progress) context.progress(p);
  };
  callbacks.checkpoint = [&run](const Frame&, const std::string& tracker_state, const PipelineStats& so_far) {
    run.Checkpoint(tracker_state, so_far);
  };
  callbacks.checkpoint_interval_s = checkpoint_interval_s;
  try {
    std::optional<StopOnInterrupt> own_stop;
    if (context.stop) {
      callbacks.stop_requested = context.stop;
    } else {
      own_stop.emplace();
      callbacks.stop_requested = own_stop->flag();
    }
    const PipelineStats stats = RunPipeline(source, *lane.tracker, lane.measures, lane.sinks, callbacks, lane.pose, threads);
    progress.Finish();
    nlohmann::json summary = run.Finish(stats);
    if (overlay) overlay->Close();
    return summary;
  } catch (const Error& e) {
    progress.Finish();
    run.Fail(e.what());
    throw;
  }
}

// The report of the run in `folder` (plots, thumbnails, report.html): written now, or handed
// to context.defer_report.
void WriteOrDeferReport(const std::string& folder, std::unique_ptr<ThumbnailKeeper> keeper, const MeasureVideoContext& context) {
  std::function<void()> write_report = [folder, kept = std::shared_ptr<ThumbnailKeeper>(std::move(keeper)), out = context.out,
                                        err = context.err]() {
    const ReportResult report = WriteReport(folder, kept.get());
    PrintReport(report, std::to_string(report.plots.size()) + " plots, " + std::to_string(report.thumbnails.size()) + " thumbnails",
                *out, *err);
  };
  if (context.defer_report) context.defer_report(std::move(write_report));
  else write_report();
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
  CheckMeasureCommand(s, c);

  TrackerRegistry trackers("tracker");
  RegisterBuiltinTrackers(&trackers);
  MeasureRegistry measures("measure");
  RegisterBuiltinMeasures(&measures);
  if (context.register_measures) context.register_measures(&measures);

  trackers.Get(s.tracker);
  const std::vector<std::string> measure_names = ResolveMeasureNames(s, measures);
  CheckOptionConflicts(vm, {s.tracker}, measure_names);
  ShareDetectionOptions(&s);
  const MeasureInput input = ResolveInput(&s);

  // Validate and open everything before touching the output folder.
  const PipelineThreads threads = PipelineThreadsFromEnvironment();
  std::unique_ptr<VideoSource> source = CreatePrefetchingSource(input.open());
  MeasureRun measure_run(s, s.tracker, measure_names, s.out, trackers, measures, input.open, source->info(), "measure",
                         OptionsToJson(options, vm));
  CheckOverlay(c, input.landmark_only);
  if (c.resume) {
    const int64_t done = measure_run.Resume();
    if (!s.quiet)
      err << "resuming after frame " << done - 1 << " (" << done << " frames done)"
          << (measure_run.exact() ? ", from its checkpoint" : ", not exactly: " + measure_run.inexact_why()) << "\n";
    source = measure_run.SkipDone(std::move(source));
  } else {
    measure_run.Start();
  }
  PipelineLane lane = measure_run.Lane();
  ExtraSinks sinks = AddSinks(c, context, measure_run.tracker().scheme(), source->info(), &lane);
  const nlohmann::json summary =
      RunToTheEnd(measure_run, *source, lane, sinks.overlay.get(), context, c.checkpoint_interval_s, s.quiet, threads);
  PrintSummary(summary, s.out, out);
  if (sinks.overlay) out << "overlay: " << c.overlay_path << " (" << sinks.overlay->frames_written() << " frames)\n";
  const int outcome = RunOutcome(summary, s.out, err);
  if (!c.no_report && (outcome == 0 || outcome == kExitTruncated)) WriteOrDeferReport(s.out, std::move(sinks.keeper), context);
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
