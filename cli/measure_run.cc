// One tracker's run of the measures over an input into a folder (see measure_run.h); its
// resumption is in measure_run_resume.cc.

#include "cli/measure_run.h"

#include <algorithm>
#include <chrono>
#include <filesystem>

#include "cli/json_file.h"
#include "cli/neutral_face.h"
#include "cli/pre_pass.h"
#include "cli/run_checkpoint.h"
#include "framework/util/errors.h"

namespace hemiface::cli {
namespace fs = std::filesystem;
namespace {

// The measures' options from `s` before the pose step and the neutral face are known.
MeasureConfig MeasureConfigOf(const MeasureSettings& s, const LandmarkScheme& scheme) {
  MeasureConfig config;
  config.scheme = scheme;
  config.procrustes = ProcrustesFromSettings(s);
  config.texture.pixels_per_iod = s.texture_pixels_per_iod;
  config.texture.equalise_halves = !s.texture_no_equalise;
  config.texture.max_surface_angle_deg = s.texture_max_angle_deg;
  return config;
}

bool Selected(const std::vector<std::string>& measure_names, const std::string& name) {
  return std::find(measure_names.begin(), measure_names.end(), name) != measure_names.end();
}

}  // namespace

MeasureRun::MeasureRun(const MeasureSettings& s, const std::string& tracker_name, const std::vector<std::string>& measure_names,
                       const std::string& out, const TrackerRegistry& trackers, const MeasureRegistry& measures,
                       const SourceFactory& open_source, const VideoInfo& info, const std::string& command,
                       const nlohmann::json& options)
    : out_(out),
      csv_path_((fs::path(out) / "frames.csv").string()),
      summary_path_((fs::path(out) / "summary.json").string()),
      overwrite_(s.overwrite),
      stills_(s.stills) {
  const TrackerRegistry::Entry& tracker_entry = trackers.Get(tracker_name);
  create_tracker_ = [create = tracker_entry.create, config = s.tracker_config] { return create(config); };
  tracker_ = create_tracker_();
  const nlohmann::json fresh_description = tracker_->Describe();
  MeasureConfig measure_config = MeasureConfigOf(s, tracker_->scheme());
  pose_ = CreatePoseStage(s.pose, measure_config.scheme, info, s.input, tracker_name, tracker_->Describe());
  measure_config.procrustes.pose_corrected = pose_ != nullptr;
  measure_config.texture.pose_masked = pose_ != nullptr;

  // The first frames are tracked with this tracker, which the main pass continues after them,
  // with their results (ContinuedTracker): they are tracked once.
  const PrePassNeeds needs = PrePassNeedsOf(s, measure_names, /*identity=*/pose_ != nullptr);
  PrePass pre_pass = RunPrePass(needs, open_source, *tracker_);
  if (needs.any()) continued_ = std::make_unique<ContinuedTracker>(tracker_.get(), pre_pass.frames);
  if (pose_) {
    const std::vector<Landmarks> identity_frames = IdentityFrames(pre_pass.frames);
    const auto start = std::chrono::steady_clock::now();
    pose_->FitIdentity(identity_frames);
    if (!pre_pass.description.is_null())
      pre_pass.description["identity_fit_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    pose_columns_ = CreatePoseColumns(s.pose.write_3d, measure_config.scheme.num_points);
    columns_.push_back(pose_columns_->ColumnNames());
  }
  if (Selected(measure_names, "movement")) {
    measure_config.movement = NeutralFace(s, measure_config.scheme, needs, pre_pass.frames, pose_.get());
    neutral_origin_ = measure_config.movement.neutral_origin;
  }
  RunOpening opening;
  for (const std::string& name : measure_names) {
    measures_.push_back(measures.Get(name).create(measure_config));
    columns_.push_back(measures_.back()->ColumnNames());
    opening.measures.push_back(measures_.back().get());
  }

  opening.command = command;
  opening.input = s.input;
  opening.info = info;
  opening.tracker = {{"name", tracker_name}, {"description", tracker_entry.description}, {"settings", fresh_description},
                     {"scheme", tracker_->scheme().name}};
  opening.pose = pose_.get();
  opening.pose_columns = pose_columns_.get();
  opening.pre_pass = pre_pass.description;
  opening.measure_names = measure_names;
  opening.options = options;
  summary_ = OpenSummary(opening);
}

MeasureRun::~MeasureRun() = default;

void MeasureRun::CheckOutput() const {
  if (!overwrite_ && (fs::exists(csv_path_) || fs::exists(summary_path_)))
    throw Error(ErrorKind::kOutput, "output folder '" + out_ + "' already holds results; pass --overwrite to replace them");
}

void MeasureRun::Start() {
  CheckOutput();
  std::error_code ec;
  fs::create_directories(out_, ec);
  if (ec || !fs::is_directory(out_)) throw Error(ErrorKind::kOutput, "cannot create output folder '" + out_ + "'");
  fs::remove(summary_path_, ec);
  fs::remove(CheckpointPath(out_), ec);  // an earlier run's (--overwrite)
  WriteJsonFile(summary_, summary_path_);
  csv_ = std::make_unique<FramesCsvWriter>(csv_path_, tracker_->scheme().num_points, columns_);
  statistics_ = std::make_unique<StatisticsSink>(columns_);
}

PipelineLane MeasureRun::Lane() {
  PipelineLane lane;
  lane.tracker = continued_ ? continued_.get() : tracker_.get();
  lane.pose = pose_.get();
  if (pose_columns_) lane.measures.push_back(pose_columns_.get());
  for (const auto& m : measures_) lane.measures.push_back(m.get());
  lane.sinks = {csv_.get(), statistics_.get()};
  return lane;
}

nlohmann::json MeasureRun::NeutralOrigin() const { return neutral_origin_; }

void MeasureRun::Fail(const std::string& error) {
  summary_["status"] = "failed";
  summary_["error"] = error;
  try {
    WriteJsonFile(summary_, summary_path_);
  } catch (const Error&) {
    // The disk that made the run fail may not take the summary either; it stays "running".
  }
}

nlohmann::json MeasureRun::Finish(const PipelineStats& stats) {
  csv_->Close();
  CompleteSummary(stats, done_, *tracker_, pose_.get(), *statistics_, &summary_);
  WriteJsonFile(summary_, summary_path_);
  // Only an interrupted run is resumed.
  std::error_code ec;
  if (!stats.interrupted) fs::remove(CheckpointPath(out_), ec);
  return summary_;
}

}  // namespace hemiface::cli
