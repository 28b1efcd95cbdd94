// A run's summary.json (see run_summary.h).

#include "cli/run_summary.h"

#include <Eigen/Core>
#include <algorithm>
#include <boost/version.hpp>
#include <filesystem>
#include <opencv2/core/version.hpp>

#include "framework/util/file_hash.h"
#include "framework/util/time_format.h"
#include "framework/util/version.h"
#include "measures/builtin_measures.h"

namespace hemiface::cli {

nlohmann::json OpenSummary(const RunOpening& run) {
  nlohmann::json summary;
  summary["hemiface_version"] = kVersion;
  summary["command"] = run.command;
  summary["started"] = NowIso8601();
  const VideoInfo& info = run.info;
  summary["input"] = {{"path", run.input}, {"kind", info.kind}, {"expected_frames", info.expected_frames},
                      {"fps", info.fps}, {"width", info.width}, {"height", info.height}};
  if (std::filesystem::is_regular_file(run.input)) summary["input"]["sha256"] = Sha256OfFile(run.input);
  summary["tracker"] = run.tracker;
  summary["pose"] = run.pose ? run.pose->Describe() : nlohmann::json({{"correction", "none"}});
  // The first frames tracked before the main pass (not in wall_time_s, the main pass's).
  if (!run.pre_pass.is_null()) summary["pre_pass"] = run.pre_pass;
  if (run.pose) summary["pose"]["columns"] = run.pose_columns->ColumnNames();
  summary["measures"] = nlohmann::json::array();
  for (size_t k = 0; k < run.measure_names.size(); ++k)
    summary["measures"].push_back(
        {{"name", run.measure_names[k]}, {"columns", run.measures[k]->ColumnNames()}, {"settings", run.measures[k]->Describe()}});
  summary["options"] = run.options;
  summary["versions"] = {{"hemiface", kVersion}, {"opencv", CV_VERSION},
                         {"eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                                       std::to_string(EIGEN_MINOR_VERSION)},
                         {"boost", BOOST_LIB_VERSION}};
  summary["status"] = "running";
  return summary;
}

void CompleteSummary(const PipelineStats& stats, const FramesDone& done, const Tracker& tracker, const HeadPoseStage* pose,
                     const StatisticsSink& statistics, nlohmann::json* summary) {
  nlohmann::json& s = *summary;
  const int64_t expected = s["input"]["expected_frames"].get<int64_t>();
  const int64_t frames = done.frames + stats.frames, success = done.success + stats.frames_success;
  std::map<std::string, int64_t> failures = done.failures;
  for (const auto& [reason, count] : stats.failure_messages) failures[reason] += count;
  s["frames"] = {{"total", frames}, {"success", success}, {"failed", frames - success}, {"failure_reasons", failures}};
  // Containers estimate their frame count from the duration: a frame or two short is not a cut.
  const bool truncated = !stats.interrupted && expected > 0 && frames < expected - std::max<int64_t>(2, expected / 100);
  if (truncated)
    s["frames"]["note"] = "the input ended at frame " + std::to_string(frames) + " of the " + std::to_string(expected) +
                          " its container announces (a file cut short?)";
  else if (!stats.interrupted && expected > 0 && frames < expected)
    s["frames"]["note"] = "the container announced " + std::to_string(expected) + " frames; " + std::to_string(frames) +
                          " could be decoded";
  s["tracker"]["settings"] = tracker.Describe();  // now with the run's counts
  if (pose) s["pose"]["run_counts"] = pose->RunCounts();
  s["statistics"] = statistics.ToJson();
  s["relations"] = nlohmann::json::object();
  for (const ColumnRelation& r : BuiltinRelations()) {
    nlohmann::json relation = statistics.Relation(r.kind, r.column_a, r.column_b);
    if (!relation.empty()) s["relations"][r.name] = relation;
  }
  s["wall_time_s"] = stats.wall_s;
  s["fps"] = stats.fps;
  s["busy_time_s"] = stats.busy_s;
  s["finished"] = NowIso8601();
  s["status"] = stats.interrupted ? "interrupted" : truncated ? "truncated" : "complete";
}

}  // namespace hemiface::cli
