// What `measure` and `compare` share (see measure_run.h).

#include "cli/measure_run.h"

#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <cassert>
#include <chrono>
#include <boost/version.hpp>
#include <cstdio>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <opencv2/core/version.hpp>
#include <sstream>

#include "cli/json_file.h"
#include "cli/run_checkpoint.h"
#include "framework/io/pts_io.h"
#include "framework/util/errors.h"
#include "framework/util/file_hash.h"
#include "framework/util/time_format.h"
#include "framework/util/version.h"

namespace hemiface::cli {
namespace fs = std::filesystem;

po::options_description RunOptions(MeasureSettings* s) {
  po::options_description run("Run");
  run.add_options()
      ("measure,m", po::value(&s->measures)->composing(), "measure(s), repeatable or comma-separated, or 'all' (default: procrustes)")
      ("stills", po::bool_switch(&s->stills), "image folder: independent photos, each detected afresh")
      ("fps", po::value(&s->folder_fps)->default_value(25.0), "image folder sequence: frames per second for timestamps")
      ("overwrite", po::bool_switch(&s->overwrite), "replace results already in the output folder")
      ("quiet,q", po::bool_switch(&s->quiet), "no progress line");
  return run;
}

po::options_description ParseRunCommand(const std::string& command, const po::options_description& general,
                                        MeasureSettings* s, bool model_option, const std::vector<std::string>& args,
                                        po::variables_map* vm) {
  po::options_description options;
  options.add(general).add(RunOptions(s)).add(TrackerAndMeasureOptions(s, model_option)).add(PoseOptions(&s->pose));
  po::positional_options_description positional;
  positional.add("input", 1);
  ParseStrict(command, args, options, positional, vm);
  CheckPoseOptions(*vm, s->pose);
  return options;
}

po::options_description TrackerAndMeasureOptions(MeasureSettings* s, bool model_option) {
  DlibTrackerOptions& d = s->tracker_config.dlib;
  po::options_description detection("Trackers dlib, aam and asm: model and face detection");
  if (model_option)
    detection.add_options()("model", po::value(&s->model),
                            ("model file (dlib default: " + d.model_path + "; aam, asm: required)").c_str());
  detection.add_options()
      ("face", po::value(&d.face)->default_value(d.face), "face to track when several: largest, center, leftmost, rightmost")
      ("verify-interval", po::value(&d.verify_interval)->default_value(d.verify_interval), "frames between re-detections around the tracked face")
      ("detect-upsample", po::value(&d.detect_upsample)->default_value(d.detect_upsample), "image doublings before full-frame detection (0-2; for faces < 80 px)")
      ("detect-threshold", po::value(&d.detect_threshold)->default_value(d.detect_threshold), "added to the HOG detector threshold");
  po::options_description dlib("Tracker dlib");
  dlib.add_options()
      ("detect-every-frame", po::bool_switch(&d.detect_every_frame), "detect on every frame instead of tracking")
      ("dlib-box-samples", po::value(&d.box_samples)->default_value(d.box_samples), "boxes the predictor runs from, landmarks averaged: 1, 5 (box shifted 2% each way) or 7 (also scaled)")
      ("dlib-mirror", po::bool_switch(&d.mirror), "also predict on the mirrored frame and average (mirror-equivariant; twice the predictor's cost)");
  AamTrackerOptions& a = s->tracker_config.aam;
  po::options_description aam("Tracker aam");
  aam.add_options()
      ("aam-fitter", po::value(&a.fitter)->default_value(a.fitter), "project-out (fast), alternating (alternating inverse compositional) or regression")
      ("aam-max-residual", po::value(&a.max_residual)->default_value(a.max_residual), "lose the face above this many times the model's training residual (p95)")
      ("aam-iterations", po::value(&a.max_iterations)->default_value(a.max_iterations), "fit iterations per pyramid level at most");
  AsmTrackerOptions& m = s->tracker_config.asm_;
  po::options_description start("Trackers aam and asm");
  start.add_options()("init", po::value(&a.init)->default_value(a.init),
                      "where each fit starts: box (the detector's box, then the previous frame) or dlib (every frame "
                      "from the dlib tracker's landmarks, refined)");
  po::options_description asm_options("Tracker asm");
  asm_options.add_options()
      ("asm-max-distance", po::value(&m.max_distance)->default_value(m.max_distance), "lose the face above this many times the model's training profile distance (p95)")
      ("asm-iterations", po::value(&m.max_iterations)->default_value(m.max_iterations), "search iterations per pyramid level at most")
      ("asm-search", po::value(&m.search_half_length)->default_value(m.search_half_length), "search this many px (of each level) either side along each normal");
  ReplayTrackerOptions& r = s->tracker_config.replay;
  po::options_description replay("Tracker replay");
  replay.add_options()
      ("landmarks", po::value(&r.landmarks_path), "landmarks to replay: frames.csv, OpenFace CSV or .pts folder")
      ("scheme", po::value(&r.scheme)->default_value(r.scheme), "landmark scheme: ibug68 or a scheme JSON file");
  po::options_description procrustes("Measure procrustes");
  procrustes.add_options()
      ("procrustes-regions", po::value(&s->procrustes_regions)->composing(), "regions to include (comma-separated; default all)")
      ("procrustes-points", po::value(&s->procrustes_points)->composing(), "point indices to include instead of regions")
      ("procrustes-weight", po::value(&s->procrustes_weights)->composing(), "REGION=W weight of a region (repeatable; default 1)")
      ("procrustes-no-midline", po::bool_switch(&s->procrustes_no_midline), "do not pair midline points with themselves");
  po::options_description texture("Measure texture");
  texture.add_options()
      ("texture-pixels-per-iod", po::value(&s->texture_pixels_per_iod)->default_value(s->texture_pixels_per_iod), "canonical frame resolution (pixels per inter-ocular distance)")
      ("texture-no-equalise", po::bool_switch(&s->texture_no_equalise), "do not equalise the two halves' mean intensity")
      ("texture-max-angle", po::value(&s->texture_max_angle_deg)->default_value(s->texture_max_angle_deg), "with the pose step: compare only mirror pixels whose surface faces the camera within this angle (degrees)");
  po::options_description movement("Measure movement (neutral face: one of --neutral-frame, --neutral-time, --neutral-landmarks; default automatic)");
  movement.add_options()
      ("neutral-frame", po::value(&s->neutral_frame), "the neutral face is this frame (0-based)")
      ("neutral-time", po::value(&s->neutral_time), "the neutral face is the first frame at or after this time (s)")
      ("neutral-landmarks", po::value(&s->neutral_landmarks), "the neutral face from a .pts file (1-based, 300-W convention)")
      ("neutral-window", po::value(&s->neutral_window)->default_value(s->neutral_window), "automatic neutral: search the first this many seconds")
      ("movement-scale", po::bool_switch(&s->movement_scale), "also allow scale when aligning a half to the neutral half")
      ("movement-no-midline", po::bool_switch(&s->movement_no_midline), "leave the midline points out of both halves");
  po::options_description all;
  all.add(detection).add(dlib).add(aam).add(asm_options).add(start).add(replay).add(procrustes).add(texture).add(movement);
  return all;
}

namespace {

int ParseInt(const std::string& text, const std::string& what) {
  try {
    size_t used = 0;
    const int value = std::stoi(text, &used);
    if (used == text.size()) return value;
  } catch (const std::exception&) {
  }
  throw Error(ErrorKind::kUsage, what + ": '" + text + "' is not an integer");
}

ProcrustesAsymmetryOptions ProcrustesFromSettings(const MeasureSettings& s) {
  ProcrustesAsymmetryOptions p;
  p.regions = SplitList(s.procrustes_regions);
  for (const std::string& point : SplitList(s.procrustes_points)) p.points.push_back(ParseInt(point, "--procrustes-points"));
  for (const std::string& item : SplitList(s.procrustes_weights)) {
    const size_t eq = item.find('=');
    double w = 0;
    try {
      if (eq == std::string::npos) throw std::invalid_argument("no =");
      size_t used = 0;
      w = std::stod(item.substr(eq + 1), &used);
      if (used != item.size() - eq - 1) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw Error(ErrorKind::kUsage, "--procrustes-weight: expected REGION=NUMBER, got '" + item + "'");
    }
    p.region_weights[item.substr(0, eq)] = w;
  }
  p.include_midline = !s.procrustes_no_midline;
  return p;
}

// Options that belong to trackers (or measures) may not be given when none of their owners
// is selected.
void CheckOwnedOptions(const po::variables_map& vm, const std::string& kind,
                       const std::vector<std::pair<std::string, std::vector<std::string>>>& owned,
                       const std::vector<std::string>& selected) {
  std::map<std::string, std::vector<std::string>> owners;
  for (const auto& [owner, names] : owned)
    for (const std::string& name : names) owners[name].push_back(owner);
  for (const auto& [name, list] : owners) {
    if (!Given(vm, name)) continue;
    bool selected_owner = false;
    for (const std::string& owner : list)
      selected_owner |= std::find(selected.begin(), selected.end(), owner) != selected.end();
    if (selected_owner) continue;
    std::string who = "'" + list.front() + "'";
    for (size_t i = 1; i < list.size(); ++i) who += (i + 1 == list.size() ? " or '" : ", '") + list[i] + "'";
    if (kind == "tracker") throw Error(ErrorKind::kUsage, "--" + name + " applies to tracker " + who + ", not '" + selected.front() + "'");
    throw Error(ErrorKind::kUsage, "--" + name + " applies to measure " + who + ", which is not selected");
  }
}

}  // namespace

void CheckOptionConflicts(const po::variables_map& vm, const std::vector<std::string>& trackers,
                          const std::vector<std::string>& measures) {
  CheckOwnedOptions(vm, "tracker",
                    {{"dlib", {"model", "face", "verify-interval", "detect-upsample", "detect-threshold", "detect-every-frame", "dlib-box-samples", "dlib-mirror"}},
                     {"aam", {"model", "face", "verify-interval", "detect-upsample", "detect-threshold", "aam-fitter",
                              "aam-max-residual", "aam-iterations", "init"}},
                     {"asm", {"model", "face", "verify-interval", "detect-upsample", "detect-threshold", "asm-max-distance",
                              "asm-iterations", "asm-search", "init"}},
                     {"replay", {"landmarks", "scheme"}}},
                    trackers);
  CheckOwnedOptions(vm, "measure",
                    {{"procrustes", {"procrustes-regions", "procrustes-points", "procrustes-weight", "procrustes-no-midline"}},
                     {"texture", {"texture-pixels-per-iod", "texture-no-equalise", "texture-max-angle"}},
                     {"movement", {"neutral-frame", "neutral-time", "neutral-landmarks", "neutral-window", "movement-scale",
                                   "movement-no-midline"}}},
                    measures);
  const int neutral_choices = Given(vm, "neutral-frame") + Given(vm, "neutral-time") + Given(vm, "neutral-landmarks");
  if (neutral_choices > 1)
    throw Error(ErrorKind::kUsage, "give at most one of --neutral-frame, --neutral-time, --neutral-landmarks");
  if (Given(vm, "neutral-window") && neutral_choices > 0)
    throw Error(ErrorKind::kUsage, "--neutral-window is for the automatic neutral face; it conflicts with the neutral given");
}

namespace {

std::string Number(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

// One frame of the pre-pass.
struct TrackedFrame {
  int64_t index = -1;
  double timestamp_s = 0;
  TrackResult track;
};

// The identity of the pose step is fitted on the frames of the first kIdentityWindowS seconds.
constexpr double kIdentityWindowS = 3.0;

// What the pre-pass must see: the identity window, and for movement the neutral frame (or
// the automatic neutral's window).
struct PrePassNeeds {
  bool identity = false;
  bool movement = false;
  bool automatic_neutral = false;
  int64_t neutral_frame = -1;
  double neutral_time = -1, neutral_window = 0;

  // Whether tracking may stop before `frame`, given that `found_neutral` is set.
  bool Done(const Frame& frame, bool found_neutral) const {
    const bool identity_done = !identity || frame.timestamp_s >= kIdentityWindowS - 1e-9;
    const bool neutral_done = !movement || (automatic_neutral ? frame.timestamp_s >= neutral_window - 1e-9 : found_neutral);
    return identity_done && neutral_done;
  }
  bool IsNeutral(const Frame& frame) const {
    return neutral_frame >= 0 ? frame.index == neutral_frame : frame.timestamp_s >= neutral_time - 1e-9;
  }
};

// Tracks the first frames of the input with a fresh source and the given tracker, before the
// main pass (the main pass streams, so it cannot look ahead): for the pose step's identity and
// the movement measure's neutral face.
std::vector<TrackedFrame> TrackFirstFrames(const PrePassNeeds& needs, const std::function<std::unique_ptr<VideoSource>()>& open_source,
                                           Tracker& tracker) {
  std::unique_ptr<VideoSource> source = open_source();
  std::vector<TrackedFrame> frames;
  bool found_neutral = false;
  Frame frame;
  while (source->Next(&frame)) {
    if (needs.Done(frame, found_neutral)) break;
    TrackedFrame tracked;
    tracked.index = frame.index;
    tracked.timestamp_s = frame.timestamp_s;
    if (frame.decode_error.empty()) {
      tracked.track = tracker.Track(frame);
    } else {
      tracked.track.message = frame.decode_error;
    }
    if (needs.movement && !needs.automatic_neutral && needs.IsNeutral(frame)) found_neutral = true;
    frames.push_back(std::move(tracked));
  }
  return frames;
}

// The main pass's tracker after a pre-pass: the pre-pass's own tracker, which gives back its
// results for the frames it tracked instead of tracking them again, then tracks on from the
// frame after them. A tracker is deterministic, so a fresh one would find the same results
// and be left in the same state (its run counts included). requires: frames from 0 on, in
// order (a run from the start, not a resumed one).
class ContinuedTracker final : public Tracker {
 public:
  ContinuedTracker(Tracker* tracker, const std::vector<TrackedFrame>& first) : tracker_(tracker) {
    for (const TrackedFrame& f : first) {
      assert(f.index == static_cast<int64_t>(first_.size()));
      first_.push_back(f.track);
    }
  }
  TrackResult Track(const Frame& frame) override {
    if (frame.index >= 0 && frame.index < static_cast<int64_t>(first_.size())) return first_[static_cast<size_t>(frame.index)];
    return tracker_->Track(frame);
  }
  const LandmarkScheme& scheme() const override { return tracker_->scheme(); }
  nlohmann::json Describe() const override { return tracker_->Describe(); }
  // The pre-pass's tracker's: while the frames it tracked are given back, it stands after
  // them, as it does again in a resumed run after its own pre-pass.
  std::optional<std::string> SaveState() const override { return tracker_->SaveState(); }
  void RestoreState(const std::string& state) override { tracker_->RestoreState(state); }

 private:
  Tracker* tracker_;
  std::vector<TrackResult> first_;
};

// The movement measure's neutral face: from a landmark file, or from the pre-pass's frames.
MovementOptions ResolveNeutral(const MeasureSettings& s, const LandmarkScheme& scheme, const PrePassNeeds& needs,
                               const std::vector<TrackedFrame>& frames) {
  MovementOptions m;
  m.allow_scale = s.movement_scale;
  m.include_midline = !s.movement_no_midline;
  if (!s.neutral_landmarks.empty()) {
    m.neutral = ReadPts(s.neutral_landmarks, scheme.num_points);
    m.neutral_origin = {{"rule", "landmark file"}, {"path", s.neutral_landmarks}, {"sha256", Sha256OfFile(s.neutral_landmarks)}};
    return m;
  }
  if (needs.automatic_neutral) {
    std::vector<NeutralCandidate> candidates;
    for (const TrackedFrame& f : frames)
      if (f.timestamp_s < s.neutral_window - 1e-9) candidates.push_back({f.index, f.track.success, f.track.landmarks.points});
    const int chosen = ChooseNeutralFrame(candidates);
    if (chosen < 0)
      throw Error(ErrorKind::kData, "no face in the first " + Number(s.neutral_window) +
                                        " s to choose a neutral face from; give --neutral-frame or --neutral-landmarks");
    m.neutral = candidates[static_cast<size_t>(chosen)].points;
    m.neutral_origin = {{"rule", "automatic: the most typical low-motion frame of the first " +
                                     Number(s.neutral_window) + " s (frames at most the median frame-to-frame change, "
                                     "nearest the median shape after similarity alignment)"},
                        {"frame", candidates[static_cast<size_t>(chosen)].frame},
                        {"frames_searched", candidates.size()}};
    return m;
  }
  const std::string which = s.neutral_frame >= 0 ? "frame " + std::to_string(s.neutral_frame)
                                                  : "time " + Number(s.neutral_time) + " s";
  const TrackedFrame* wanted = nullptr;
  for (const TrackedFrame& f : frames)
    if (!wanted && (s.neutral_frame >= 0 ? f.index == s.neutral_frame : f.timestamp_s >= s.neutral_time - 1e-9)) wanted = &f;
  if (!wanted) throw Error(ErrorKind::kUsage, "neutral " + which + " is past the end of the input");
  if (!wanted->track.success)
    throw Error(ErrorKind::kData, "neutral " + which + " (frame " + std::to_string(wanted->index) + ") has no face (" +
                                      wanted->track.message + "); choose another");
  m.neutral = wanted->track.landmarks.points;
  m.neutral_origin = {{"rule", s.neutral_frame >= 0 ? "--neutral-frame" : "--neutral-time"}, {"frame", wanted->index}};
  return m;
}

}  // namespace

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

std::vector<std::string> ResolveMeasureNames(const MeasureSettings& s, const MeasureRegistry& measures) {
  std::vector<std::string> names = SplitList(s.measures);
  if (names.empty()) names = {"procrustes"};
  if (std::find(names.begin(), names.end(), "all") != names.end()) {
    names.clear();
    for (const auto& e : measures.entries()) names.push_back(e.name);
  }
  for (const std::string& name : names) measures.Get(name);
  // A measure named twice is measured once (its columns would otherwise repeat).
  std::vector<std::string> unique_names;
  for (const std::string& name : names)
    if (std::find(unique_names.begin(), unique_names.end(), name) == unique_names.end()) unique_names.push_back(name);
  return unique_names;
}

void ShareDetectionOptions(MeasureSettings* s) {
  const DlibTrackerOptions& d = s->tracker_config.dlib;
  AamTrackerOptions& a = s->tracker_config.aam;
  AsmTrackerOptions& m = s->tracker_config.asm_;
  a.detector.face = m.detector.face = d.face;
  a.detector.upsample = m.detector.upsample = d.detect_upsample;
  a.detector.threshold = m.detector.threshold = d.detect_threshold;
  a.verify_interval = m.verify_interval = d.verify_interval;
  // --init dlib: the dlib tracker with the detection options and its default model (--model is
  // the AAM's or ASM's).
  m.init = a.init;
  a.init_dlib = m.init_dlib = d;
  if (!s->model.empty()) s->tracker_config.dlib.model_path = a.model_path = m.model_path = s->model;
}

MeasureRun::MeasureRun(const MeasureSettings& s, const std::string& tracker_name, const std::vector<std::string>& measure_names,
                       const std::string& out, const TrackerRegistry& trackers, const MeasureRegistry& measures,
                       const SourceFactory& open_source, const VideoInfo& info, const std::string& command,
                       const nlohmann::json& options)
    : out_(out) {
  const TrackerRegistry::Entry& tracker_entry = trackers.Get(tracker_name);
  create_tracker_ = [create = tracker_entry.create, config = s.tracker_config] { return create(config); };
  tracker_ = create_tracker_();
  const nlohmann::json fresh_description = tracker_->Describe();
  MeasureConfig measure_config;
  measure_config.scheme = tracker_->scheme();
  measure_config.procrustes = ProcrustesFromSettings(s);
  measure_config.texture.pixels_per_iod = s.texture_pixels_per_iod;
  measure_config.texture.equalise_halves = !s.texture_no_equalise;
  pose_ = CreatePoseStage(s.pose, measure_config.scheme, info, s.input, tracker_name, tracker_->Describe());
  measure_config.procrustes.pose_corrected = pose_ != nullptr;
  measure_config.texture.pose_masked = pose_ != nullptr;
  measure_config.texture.max_surface_angle_deg = s.texture_max_angle_deg;
  PrePassNeeds needs;
  needs.identity = pose_ != nullptr;
  needs.movement = std::find(measure_names.begin(), measure_names.end(), "movement") != measure_names.end() &&
                   s.neutral_landmarks.empty();
  if (needs.movement) {
    if (s.neutral_frame < -1 || (s.neutral_time < 0 && s.neutral_time != -1))
      throw Error(ErrorKind::kUsage, "--neutral-frame and --neutral-time must be >= 0");
    if (!(s.neutral_window > 0)) throw Error(ErrorKind::kUsage, "--neutral-window must be > 0");
    needs.automatic_neutral = s.neutral_frame < 0 && s.neutral_time < 0;
    needs.neutral_frame = s.neutral_frame;
    needs.neutral_time = s.neutral_time;
    needs.neutral_window = s.neutral_window;
  }
  std::vector<TrackedFrame> first_frames;
  if (needs.identity || needs.movement) {
    // The first frames are tracked with this tracker, which the main pass continues after
    // them, with their results (ContinuedTracker): they are tracked once.
    const auto start = std::chrono::steady_clock::now();
    first_frames = TrackFirstFrames(needs, open_source, *tracker_);
    continued_ = std::make_unique<ContinuedTracker>(tracker_.get(), first_frames);
    pre_pass_ = {{"frames", first_frames.size()},
                 {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()},
                 {"why", needs.identity ? "the pose step's identity from the first frames" : "the neutral face"}};
  }
  if (pose_) {
    std::vector<Landmarks> identity_frames;
    for (const TrackedFrame& f : first_frames)
      if (f.track.success && f.timestamp_s < kIdentityWindowS - 1e-9) identity_frames.push_back(f.track.landmarks);
    const auto start = std::chrono::steady_clock::now();
    pose_->FitIdentity(identity_frames);
    if (!pre_pass_.is_null())
      pre_pass_["identity_fit_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    pose_columns_ = CreatePoseColumns(s.pose.write_3d, measure_config.scheme.num_points);
    columns_.push_back(pose_columns_->ColumnNames());
  }
  if (std::find(measure_names.begin(), measure_names.end(), "movement") != measure_names.end()) {
    measure_config.movement = ResolveNeutral(s, measure_config.scheme, needs, first_frames);
    if (pose_) {
      // Movement in the head's frame: the neutral face seen from the front. A neutral frame of
      // the input is fitted as the main pass will fit it (from frame 0 on), so that its own
      // movement is 0; one from a file on its own.
      std::vector<const Landmarks*> sequence;
      const int64_t neutral_frame = measure_config.movement.neutral_origin.value("frame", int64_t{-1});
      for (const TrackedFrame& f : first_frames) {
        if (f.index > neutral_frame) break;
        sequence.push_back(f.track.success ? &f.track.landmarks : nullptr);
      }
      const HeadPose neutral = neutral_frame >= 0 && !sequence.empty() && sequence.back()
                                   ? pose_->FitAsInSequence(sequence)
                                   : pose_->FitOne(Landmarks::AllVisible(measure_config.movement.neutral));
      if (!neutral.success)
        throw Error(ErrorKind::kData, "the neutral face's head pose could not be fitted (" + neutral.message +
                                          "); choose another neutral face, or give --pose-correction none");
      measure_config.movement.neutral = neutral.frontal;
      measure_config.movement.neutral_px_per_mm = neutral.px_per_mm;
      measure_config.movement.neutral_yaw = neutral.euler.y();
      measure_config.movement.pose_corrected = true;
      measure_config.movement.neutral_origin["head_pose"] = {{"pose_Rx", neutral.euler.x()}, {"pose_Ry", neutral.euler.y()},
                                                             {"pose_Rz", neutral.euler.z()}};
    }
    neutral_origin_ = measure_config.movement.neutral_origin;
  }
  for (const std::string& name : measure_names) {
    measures_.push_back(measures.Get(name).create(measure_config));
    columns_.push_back(measures_.back()->ColumnNames());
  }
  overwrite_ = s.overwrite;
  stills_ = s.stills;
  csv_path_ = (fs::path(out) / "frames.csv").string();
  summary_path_ = (fs::path(out) / "summary.json").string();

  summary_["hemiface_version"] = kVersion;
  summary_["command"] = command;
  summary_["started"] = NowIso8601();
  summary_["input"] = {{"path", s.input}, {"kind", info.kind}, {"expected_frames", info.expected_frames},
                       {"fps", info.fps}, {"width", info.width}, {"height", info.height}};
  if (fs::is_regular_file(s.input)) summary_["input"]["sha256"] = Sha256OfFile(s.input);
  summary_["tracker"] = {{"name", tracker_name}, {"description", tracker_entry.description}, {"settings", fresh_description},
                         {"scheme", tracker_->scheme().name}};
  summary_["pose"] = pose_ ? pose_->Describe() : nlohmann::json({{"correction", "none"}});
  // The first frames tracked before the main pass (not in wall_time_s, the main pass's).
  if (!pre_pass_.is_null()) summary_["pre_pass"] = pre_pass_;
  if (pose_) summary_["pose"]["columns"] = pose_columns_->ColumnNames();
  summary_["measures"] = nlohmann::json::array();
  for (size_t k = 0; k < measure_names.size(); ++k)
    summary_["measures"].push_back({{"name", measure_names[k]}, {"columns", measures_[k]->ColumnNames()}, {"settings", measures_[k]->Describe()}});
  summary_["options"] = options;
  summary_["versions"] = {{"hemiface", kVersion}, {"opencv", CV_VERSION},
                          {"eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                                        std::to_string(EIGEN_MINOR_VERSION)},
                          {"boost", BOOST_LIB_VERSION}};
  summary_["status"] = "running";
}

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

namespace {

// The options that may differ between an interrupted run and its resumption.
bool MayDifferOnResume(const std::string& option) {
  static const char* const kNames[] = {"input", "out", "resume", "overwrite", "quiet", "no-report", "overlay", "help",
                                       "checkpoint-interval"};
  return std::find(std::begin(kNames), std::end(kNames), option) != std::end(kNames);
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

}  // namespace

int64_t MeasureRun::Resume() {
  if (!fs::exists(summary_path_) || !fs::exists(csv_path_))
    throw Error(ErrorKind::kUsage, "--resume: '" + out_ + "' holds no run to resume (no summary.json and frames.csv)");
  const nlohmann::json earlier = ReadJsonFile(summary_path_);
  const std::string status = earlier.value("status", "");
  // "running": killed without a chance to say so; "failed": e.g. a full disk, since freed.
  if (status != "interrupted" && status != "running" && status != "failed")
    throw Error(ErrorKind::kUsage, "--resume: the run in '" + out_ + "' is " + (status.empty() ? "of unknown status" : status) +
                                       ", not interrupted; nothing to resume");
  auto differ = [&](const std::string& what) {
    return Error(ErrorKind::kUsage, "--resume: " + what + " differs from the interrupted run's in '" + out_ + "'");
  };
  if (earlier.value("/input/sha256"_json_pointer, std::string()) != summary_.value("/input/sha256"_json_pointer, std::string()))
    throw differ("the input (SHA-256)");
  for (const auto& [name, value] : summary_["options"].items()) {
    if (MayDifferOnResume(name)) continue;
    if (!earlier["options"].contains(name) || earlier["options"][name] != value) throw differ("option --" + name);
  }
  if (earlier["tracker"]["name"] != summary_["tracker"]["name"]) throw differ("the tracker");
  if (earlier["measures"] != summary_["measures"])
    throw differ("the measures' settings (for movement, the neutral face)");
  nlohmann::json earlier_pose = earlier.value("pose", nlohmann::json());
  if (earlier_pose.is_object()) earlier_pose.erase("run_counts");
  if (earlier_pose != summary_["pose"]) throw differ("the pose step (its settings or the identity fitted)");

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
    throw differ("the columns of frames.csv");
  statistics_ = std::make_unique<StatisticsSink>(columns_);
  for (size_t row = 0; row < done.frame.size(); ++row) {
    if (done.frame[row] != static_cast<int64_t>(row))
      throw Error(ErrorKind::kData, "--resume: '" + csv_path_ + "' row " + std::to_string(row + 1) + " is frame " +
                                        std::to_string(done.frame[row]) + ", expected " + std::to_string(row));
    // A measure gave a value for a frame when any of its fields is not empty.
    Frame frame;
    frame.index = done.frame[row];
    TrackResult track;
    track.success = done.success[row];
    std::vector<MeasureResult> results(columns_.size());
    size_t column = 0;
    for (size_t k = 0; k < columns_.size(); ++k) {
      for (size_t c = 0; c < columns_[k].size(); ++c, ++column) {
        const double value = done.values[column][row];
        results[k].values.push_back(value);
        results[k].valid = results[k].valid || std::isfinite(value);
      }
    }
    statistics_->Consume(frame, track, results);
    done_success_ += track.success ? 1 : 0;
    // Without a checkpoint, the pose step carries on from these frames as the uninterrupted
    // run did (its turn calibration covers every frame so far; a frame without a face breaks
    // the warm start), up to the landmarks' rounding in frames.csv.
    if (pose_ && !checkpoint) {
      frame.starts_sequence = row == 0 || stills_;
      if (track.success) track.landmarks = Landmarks::AllVisible(done.landmarks[row]);  // all finite (ReadFramesCsv)
      pose_->Replay(frame, &track);
    }
  }
  done_frames_ = static_cast<int64_t>(done.frame.size());
  if (checkpoint) {
    // A state that does not read back is not resumable at all: the file is damaged.
    try {
      (continued_ ? continued_.get() : tracker_.get())->RestoreState(checkpoint->tracker_state);
      if (pose_ && !checkpoint->pose_state) throw Error(ErrorKind::kData, "it has no pose step state");
      if (pose_) pose_->RestoreState(*checkpoint->pose_state);
    } catch (const Error& e) {
      throw Error(ErrorKind::kData, "--resume: checkpoint.bin in '" + out_ + "' does not fit this run (" + e.what() +
                                        "); remove it to resume without it");
    }
    done_failures_ = checkpoint->failures;
  } else if (status == "interrupted" && earlier.contains("frames")) {
    for (const auto& [reason, count] : earlier["frames"]["failure_reasons"].items()) done_failures_[reason] += count.get<int64_t>();
  } else if (done_frames_ > done_success_) {
    done_failures_["reason not recorded (the run was " + std::string(status == "failed" ? "failed" : "killed") + ")"] =
        done_frames_ - done_success_;
  }
  if (earlier.contains("resumed")) earlier_runs_ = earlier["resumed"]["earlier_runs"];
  nlohmann::json run = {{"started", earlier.value("started", "")}, {"status", status}};
  for (const char* key : {"finished", "wall_time_s", "fps"})
    if (earlier.contains(key)) run[key] = earlier[key];
  run["frames_kept"] = done_frames_;
  earlier_runs_.push_back(run);
  summary_["resumed"] = {{"from_frame", done_frames_}, {"earlier_runs", earlier_runs_}, {"exact", exact_}};
  if (!exact_) summary_["resumed"]["why_not_exact"] = inexact_why_;
  WriteJsonFile(summary_, summary_path_);
  csv_ = std::make_unique<FramesCsvWriter>(csv_path_, tracker_->scheme().num_points, columns_, /*append=*/true);
  return done_frames_;
}

std::unique_ptr<VideoSource> MeasureRun::SkipDone(std::unique_ptr<VideoSource> source) {
  const int64_t warm_up = exact_ ? 0 : std::min(done_frames_, kResumeWarmUpFrames);
  source = SkipFrames(std::move(source), done_frames_ - warm_up, exact_);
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
  checkpoint.frames = done_frames_ + so_far.frames;
  checkpoint.csv_bytes = csv_->bytes();
  checkpoint.failures = done_failures_;
  for (const auto& [reason, count] : so_far.failure_messages) checkpoint.failures[reason] += count;
  checkpoint.tracker_state = tracker_state;
  if (pose_) checkpoint.pose_state = pose_->SaveState();
  WriteCheckpoint(out_, summary_.value("/input/sha256"_json_pointer, std::string()), tracker_->scheme().name, checkpoint);
}

void MeasureRun::Fail(const std::string& error) {
  summary_["status"] = "failed";
  summary_["error"] = error;
  try {
    WriteJsonFile(summary_, summary_path_);
  } catch (const Error&) {
    // The disk that made the run fail may not take the summary either; it stays "running".
  }
}

MeasureRun::~MeasureRun() = default;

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

nlohmann::json MeasureRun::Finish(const PipelineStats& stats) {
  csv_->Close();
  const int64_t expected = summary_["input"]["expected_frames"].get<int64_t>();
  const int64_t frames = done_frames_ + stats.frames, success = done_success_ + stats.frames_success;
  std::map<std::string, int64_t> failures = done_failures_;
  for (const auto& [reason, count] : stats.failure_messages) failures[reason] += count;
  summary_["frames"] = {{"total", frames}, {"success", success}, {"failed", frames - success}, {"failure_reasons", failures}};
  // Containers estimate their frame count from the duration: a frame or two short is not a cut.
  const bool truncated = !stats.interrupted && expected > 0 && frames < expected - std::max<int64_t>(2, expected / 100);
  if (truncated)
    summary_["frames"]["note"] = "the input ended at frame " + std::to_string(frames) + " of the " +
                                 std::to_string(expected) + " its container announces (a file cut short?)";
  else if (!stats.interrupted && expected > 0 && frames < expected)
    summary_["frames"]["note"] = "the container announced " + std::to_string(expected) + " frames; " +
                                 std::to_string(frames) + " could be decoded";
  summary_["tracker"]["settings"] = tracker_->Describe();  // now with the run's counts
  if (pose_) summary_["pose"]["run_counts"] = pose_->RunCounts();
  summary_["statistics"] = statistics_->ToJson();
  summary_["relations"] = nlohmann::json::object();
  for (const ColumnRelation& r : BuiltinRelations()) {
    nlohmann::json relation = statistics_->Relation(r.kind, r.column_a, r.column_b);
    if (!relation.empty()) summary_["relations"][r.name] = relation;
  }
  summary_["wall_time_s"] = stats.wall_s;
  summary_["fps"] = stats.fps;
  summary_["busy_time_s"] = stats.busy_s;
  summary_["finished"] = NowIso8601();
  summary_["status"] = stats.interrupted ? "interrupted" : truncated ? "truncated" : "complete";
  WriteJsonFile(summary_, summary_path_);
  // Only an interrupted run is resumed.
  std::error_code ec;
  if (!stats.interrupted) fs::remove(CheckpointPath(out_), ec);
  return summary_;
}

}  // namespace hemiface::cli
