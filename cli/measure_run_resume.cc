// A run resumed (--resume), the frames it skips, and its checkpoints (see measure_run.h).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>

#include "cli/json_file.h"
#include "cli/measure_run.h"
#include "cli/run_checkpoint.h"
#include "framework/util/errors.h"

namespace hemiface::cli {
namespace fs = std::filesystem;
namespace {

using Columns = std::vector<std::vector<std::string>>;

Error Differs(const std::string& what, const std::string& out) {
  return Error(ErrorKind::kUsage, "--resume: " + what + " differs from the interrupted run's in '" + out + "'");
}

// The summary.json of the run in `out`, if it is one to resume ("running": killed without a
// chance to say so; "failed": e.g. a full disk, since freed). Error(kUsage) otherwise.
nlohmann::json ReadInterruptedSummary(const std::string& out, const std::string& summary_path, const std::string& csv_path) {
  if (!fs::exists(summary_path) || !fs::exists(csv_path))
    throw Error(ErrorKind::kUsage, "--resume: '" + out + "' holds no run to resume (no summary.json and frames.csv)");
  nlohmann::json earlier = ReadJsonFile(summary_path);
  const std::string status = earlier.value("status", "");
  if (status != "interrupted" && status != "running" && status != "failed")
    throw Error(ErrorKind::kUsage, "--resume: the run in '" + out + "' is " + (status.empty() ? "of unknown status" : status) +
                                       ", not interrupted; nothing to resume");
  return earlier;
}

// Error(kUsage) naming what of the `earlier` run differs from this one's `summary`: the input,
// an option that may not differ, the tracker, the measures' settings or the pose step.
void CheckSameRun(const nlohmann::json& earlier, const nlohmann::json& summary, const std::string& out) {
  if (earlier.value("/input/sha256"_json_pointer, std::string()) != summary.value("/input/sha256"_json_pointer, std::string()))
    throw Differs("the input (SHA-256)", out);
  for (const auto& [name, value] : summary["options"].items()) {
    if (MayDifferOnResume(name)) continue;  // kOptionTable's resume column
    if (!earlier["options"].contains(name) || earlier["options"][name] != value) throw Differs("option --" + name, out);
  }
  if (earlier["tracker"]["name"] != summary["tracker"]["name"]) throw Differs("the tracker", out);
  if (earlier["measures"] != summary["measures"]) throw Differs("the measures' settings (for movement, the neutral face)", out);
  nlohmann::json earlier_pose = earlier.value("pose", nlohmann::json());
  if (earlier_pose.is_object()) earlier_pose.erase("run_counts");
  if (earlier_pose != summary["pose"]) throw Differs("the pose step (its settings or the identity fitted)", out);
}

// Drops a last line without its newline (a row cut short when the run was killed). Reads
// only the file's tail: a row is a few KB.
void DropIncompleteLastRow(const std::string& path) {
  constexpr uintmax_t kTail = 1 << 20;
  const uintmax_t size = fs::file_size(path);
  const uintmax_t start = size > kTail ? size - kTail : 0;
  std::ifstream in(path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(start));
  std::string tail(static_cast<size_t>(size - start), '\0');
  in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  if (!in) throw Error(ErrorKind::kInput, "--resume: cannot read '" + path + "'");
  if (tail.empty() || tail.back() == '\n') return;
  const size_t end = tail.rfind('\n');
  if (end == std::string::npos)
    throw Error(ErrorKind::kData, "--resume: '" + path + "' " +
                                      (start == 0 ? "has no complete header line" : "ends in a line over 1 MB long"));
  std::error_code ec;
  fs::resize_file(path, start + end + 1, ec);
  if (ec) throw Error(ErrorKind::kOutput, "--resume: cannot truncate '" + path + "': " + ec.message());
}

// The rows `done` of frames.csv (at `csv_path`, with `columns`) into `statistics`, and into
// `refit_pose` when given (a resumption without a checkpoint); returns how many had a face.
int64_t ReplayDoneRows(const FramesTable& done, const Columns& columns, bool stills, const std::string& csv_path,
                       HeadPoseStage* refit_pose, StatisticsSink* statistics) {
  int64_t success = 0;
  for (size_t row = 0; row < done.frame.size(); ++row) {
    if (done.frame[row] != static_cast<int64_t>(row))
      throw Error(ErrorKind::kData, "--resume: '" + csv_path + "' row " + std::to_string(row + 1) + " is frame " +
                                        std::to_string(done.frame[row]) + ", expected " + std::to_string(row));
    // A measure gave a value for a frame when any of its fields is not empty.
    Frame frame;
    frame.index = done.frame[row];
    TrackResult track;
    track.success = done.success[row];
    std::vector<MeasureResult> results(columns.size());
    size_t column = 0;
    for (size_t k = 0; k < columns.size(); ++k) {
      for (size_t c = 0; c < columns[k].size(); ++c, ++column) {
        const double value = done.values[column][row];
        results[k].values.push_back(value);
        results[k].valid = results[k].valid || std::isfinite(value);
      }
    }
    statistics->Consume(frame, track, results);
    success += track.success ? 1 : 0;
    // Without a checkpoint, the pose step carries on from these frames as the uninterrupted
    // run did (its turn calibration covers every frame so far; a frame without a face breaks
    // the warm start), up to the landmarks' rounding in frames.csv.
    if (refit_pose) {
      frame.starts_sequence = row == 0 || stills;
      if (track.success) track.landmarks = Landmarks::AllVisible(done.landmarks[row]);  // all finite (ReadFramesCsv)
      refit_pose->Replay(frame, &track);
    }
  }
  return success;
}

// The tracker's and the pose step's state from `checkpoint`. A state that does not read back
// is not resumable at all: the file is damaged (Error(kData)).
void RestoreState(const RunCheckpoint& checkpoint, const std::string& out, Tracker* tracker, HeadPoseStage* pose) {
  try {
    tracker->RestoreState(checkpoint.tracker_state);
    if (pose && !checkpoint.pose_state) throw Error(ErrorKind::kData, "it has no pose step state");
    if (pose) pose->RestoreState(*checkpoint.pose_state);
  } catch (const Error& e) {
    throw Error(ErrorKind::kData, "--resume: checkpoint.bin in '" + out + "' does not fit this run (" + e.what() +
                                      "); remove it to resume without it");
  }
}

// Why the frames `done` had no face, without a checkpoint: as the `earlier` run counted them
// if it could, else not recorded.
std::map<std::string, int64_t> FailuresOfEarlierRun(const nlohmann::json& earlier, const FramesDone& done) {
  std::map<std::string, int64_t> failures;
  const std::string status = earlier.value("status", "");
  if (status == "interrupted" && earlier.contains("frames")) {
    for (const auto& [reason, count] : earlier["frames"]["failure_reasons"].items()) failures[reason] += count.get<int64_t>();
  } else if (done.frames > done.success) {
    failures["reason not recorded (the run was " + std::string(status == "failed" ? "failed" : "killed") + ")"] =
        done.frames - done.success;
  }
  return failures;
}

// summary.json's "resumed": the frame it goes on from, the runs before it, whether exactly.
nlohmann::json Resumption(const nlohmann::json& earlier, int64_t frames_kept, bool exact, const std::string& inexact_why) {
  nlohmann::json earlier_runs = earlier.contains("resumed") ? earlier["resumed"]["earlier_runs"] : nlohmann::json::array();
  nlohmann::json run = {{"started", earlier.value("started", "")}, {"status", earlier.value("status", "")}};
  for (const char* key : {"finished", "wall_time_s", "fps"})
    if (earlier.contains(key)) run[key] = earlier[key];
  run["frames_kept"] = frames_kept;
  earlier_runs.push_back(run);
  nlohmann::json resumed = {{"from_frame", frames_kept}, {"earlier_runs", earlier_runs}, {"exact", exact}};
  if (!exact) resumed["why_not_exact"] = inexact_why;
  return resumed;
}

}  // namespace

int64_t MeasureRun::Resume() {
  const nlohmann::json earlier = ReadInterruptedSummary(out_, summary_path_, csv_path_);
  CheckSameRun(earlier, summary_, out_);

  const std::string sha256 = summary_.value("/input/sha256"_json_pointer, std::string());
  const std::optional<RunCheckpoint> checkpoint = ReadCheckpoint(out_, sha256, tracker_->scheme().name, &inexact_why_);
  exact_ = checkpoint.has_value();
  if (checkpoint) {
    // The rows after the checkpoint's frames are measured again, as the run would have.
    std::error_code ec;
    fs::resize_file(csv_path_, static_cast<uintmax_t>(checkpoint->csv_bytes), ec);
    if (ec) throw Error(ErrorKind::kOutput, "--resume: cannot truncate '" + csv_path_ + "': " + ec.message());
  } else {
    // The resumed pass starts after the frames done, with a fresh tracker (SkipDone warms it up).
    continued_.reset();
    tracker_ = create_tracker_();
    DropIncompleteLastRow(csv_path_);
  }
  const FramesTable done = ReadFramesCsv(csv_path_);
  if (checkpoint && static_cast<int64_t>(done.frame.size()) != checkpoint->frames)
    throw Error(ErrorKind::kData, "--resume: '" + csv_path_ + "' holds " + std::to_string(done.frame.size()) +
                                      " frames where checkpoint.bin says " + std::to_string(checkpoint->frames) +
                                      "; remove checkpoint.bin to resume without it");
  std::vector<std::string> flat;
  for (const auto& columns : columns_) flat.insert(flat.end(), columns.begin(), columns.end());
  if (done.num_points != tracker_->scheme().num_points || done.value_columns != flat)
    throw Differs("the columns of frames.csv", out_);
  statistics_ = std::make_unique<StatisticsSink>(columns_);
  done_.success = ReplayDoneRows(done, columns_, stills_, csv_path_, checkpoint ? nullptr : pose_.get(), statistics_.get());
  done_.frames = static_cast<int64_t>(done.frame.size());
  if (checkpoint) {
    RestoreState(*checkpoint, out_, continued_ ? continued_.get() : tracker_.get(), pose_.get());
    done_.failures = checkpoint->failures;
  } else {
    done_.failures = FailuresOfEarlierRun(earlier, done_);
  }
  summary_["resumed"] = Resumption(earlier, done_.frames, exact_, inexact_why_);
  WriteJsonFile(summary_, summary_path_);
  csv_ = std::make_unique<FramesCsvWriter>(csv_path_, tracker_->scheme().num_points, columns_, /*append=*/true);
  return done_.frames;
}

std::unique_ptr<VideoSource> MeasureRun::SkipDone(std::unique_ptr<VideoSource> source) {
  const int64_t warm_up = exact_ ? 0 : std::min(done_.frames, kResumeWarmUpFrames);
  source = SkipFrames(std::move(source), done_.frames - warm_up, exact_);
  Frame frame;
  for (int64_t i = 0; i < warm_up && source->Next(&frame); ++i) {
    if (!frame.decode_error.empty()) continue;
    TrackResult track = tracker_->Track(frame);
    if (pose_) pose_->Process(frame, &track);
  }
  return source;
}

void MeasureRun::Checkpoint(const std::string& tracker_state, const PipelineStats& so_far) {
  RunCheckpoint checkpoint;
  // The frames so far: the earlier runs' and this pass's, in order from frame 0.
  checkpoint.frames = done_.frames + so_far.frames;
  checkpoint.csv_bytes = csv_->bytes();
  checkpoint.failures = done_.failures;
  for (const auto& [reason, count] : so_far.failure_messages) checkpoint.failures[reason] += count;
  checkpoint.tracker_state = tracker_state;
  if (pose_) checkpoint.pose_state = pose_->SaveState();
  WriteCheckpoint(out_, summary_.value("/input/sha256"_json_pointer, std::string()), tracker_->scheme().name, checkpoint);
}

}  // namespace hemiface::cli
