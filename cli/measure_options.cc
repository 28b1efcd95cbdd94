// The settings of a measure run and their parsing (see measure_options.h).

#include "cli/measure_options.h"

#include <algorithm>
#include <filesystem>
#include <iterator>
#include <map>

#include "framework/util/errors.h"

namespace hemiface::cli {
namespace fs = std::filesystem;
namespace {

constexpr bool OptionNamesUnique() {
  for (size_t i = 0; i < std::size(kOptionTable); ++i)
    for (size_t j = 0; j < i; ++j)
      if (kOptionTable[i].name == kOptionTable[j].name) return false;
  return true;
}
static_assert(OptionNamesUnique(), "an option has two rows in kOptionTable");

// The pose step's options, then the others' that need it (kOptionTable's pose column), may
// not be given with --pose-correction none.
void CheckPoseStepOptions(const po::variables_map& vm, const PoseSettings& s) {
  if (s.enabled()) return;
  for (const bool own : {true, false})
    for (const OptionRow& option : kOptionTable)
      if (option.needs_pose_step && (option.part == kPosePart) == own && Given(vm, std::string(option.name)))
        throw Error(ErrorKind::kUsage,
                    "--" + std::string(option.name) + " applies to the pose step, which --pose-correction none turns off");
}

}  // namespace

const OptionRow* FindOption(std::string_view name) {
  for (const OptionRow& option : kOptionTable)
    if (option.name == name) return &option;
  return nullptr;
}

bool MayDifferOnResume(const std::string& name) {
  const OptionRow* option = FindOption(name);
  return option && option->may_differ_on_resume;
}

bool IsLandmarkInput(const std::string& path) {
  const std::string extension = fs::path(path).extension().string();
  return fs::is_directory(path) || extension == ".csv" || extension == ".CSV";
}

unsigned InputKindOf(const std::string& input, bool stills, bool replays_input) {
  std::error_code ec;
  if (input.empty() || !fs::exists(input, ec)) return 0;
  if (replays_input) return IsLandmarkInput(input) ? kLandmarkInput : 0u;
  if (fs::is_directory(input, ec)) return stills ? kStillsInput : kImageSequenceInput;
  return kVideoInput;
}

po::options_description MeasureCommandOptions(MeasureSettings* s, MeasureCommandSettings* c) {
  po::options_description general("General");
  general.add_options()
      ("help,h", "show this help")
      ("input", po::value(&s->input), "video file, image folder, or (with --tracker replay and no --landmarks) a landmark file")
      ("out,o", po::value(&s->out), "output folder (required): frames.csv, summary.json")
      ("tracker,t", po::value(&s->tracker)->default_value("dlib"), "tracker (see 'hemiface list')")
      ("resume", po::bool_switch(&c->resume),
       "continue the interrupted run in --out (same input and options): exactly, from its checkpoint.bin")
      ("checkpoint-interval", po::value(&c->checkpoint_interval_s)->default_value(5.0, "5"),
       "seconds between checkpoints (checkpoint.bin, for --resume); also one when SIGINT or SIGTERM stops the run")
      ("no-report", po::bool_switch(&c->no_report), "no plots, thumbnails or report.html (see 'hemiface report')")
      ("overlay", po::value(&c->overlay_path), "also write this video (.mp4): the input with landmarks and asymmetry drawn");
  return general;
}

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
  CheckPoseStepOptions(*vm, s->pose);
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

}  // namespace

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

namespace {

// Options that belong to trackers (or measures: `part`) may not be given when none of their
// owners is selected. The first given, by name, is named.
void CheckOwnedOptions(const po::variables_map& vm, OptionPart part, const std::vector<std::string>& selected) {
  std::map<std::string, std::vector<std::string>> owners;
  for (const OptionRow& option : kOptionTable)
    if (option.part == part) owners[std::string(option.name)] = SplitList({std::string(option.owners)});
  for (const auto& [name, list] : owners) {
    if (!Given(vm, name)) continue;
    bool selected_owner = false;
    for (const std::string& owner : list)
      selected_owner |= std::find(selected.begin(), selected.end(), owner) != selected.end();
    if (selected_owner) continue;
    std::string who = "'" + list.front() + "'";
    for (size_t i = 1; i < list.size(); ++i) who += (i + 1 == list.size() ? " or '" : ", '") + list[i] + "'";
    if (part == kTrackerPart) throw Error(ErrorKind::kUsage, "--" + name + " applies to tracker " + who + ", not '" + selected.front() + "'");
    throw Error(ErrorKind::kUsage, "--" + name + " applies to measure " + who + ", which is not selected");
  }
}

// What an input of `kind` is, and what the kinds of input in `inputs` are, for a message.
std::string InputKindText(unsigned kind) {
  switch (kind) {
    case kVideoInput: return "a video file";
    case kImageSequenceInput: return "an image sequence (an image folder without --stills)";
    case kStillsInput: return "an image folder of --stills";
    case kLandmarkInput: return "landmarks, with their own timestamps";
    case kImageFolderInput: return "an image folder";
    case kTrackedInput: return "a video or an image sequence (a face tracked from frame to frame)";
    case kTimedInput: return "a video, an image sequence or landmarks (frames with timestamps)";
    default: return "other inputs";
  }
}

// Options given that do nothing for the input vm's INPUT is (kOptionTable's inputs).
void CheckInputOptions(const po::variables_map& vm) {
  const auto input = vm.find("input"), tracker = vm.find("tracker"), landmarks = vm.find("landmarks");
  if (input == vm.end() || input->second.empty()) return;
  const bool replays_input = tracker != vm.end() && !tracker->second.empty() && tracker->second.as<std::string>() == "replay" &&
                             (landmarks == vm.end() || landmarks->second.as<std::string>().empty());
  const std::string path = input->second.as<std::string>();
  const unsigned kind = InputKindOf(path, Given(vm, "stills"), replays_input);
  if (kind == 0) return;
  for (const OptionRow& option : kOptionTable)
    if (!(option.inputs & kind) && Given(vm, std::string(option.name)))
      throw Error(ErrorKind::kUsage, "--" + std::string(option.name) + " does nothing for INPUT '" + path + "' (" +
                                         InputKindText(kind) + "); it applies to " + InputKindText(option.inputs));
}

}  // namespace

void CheckOptionConflicts(const po::variables_map& vm, const std::vector<std::string>& trackers,
                          const std::vector<std::string>& measures) {
  CheckOwnedOptions(vm, kTrackerPart, trackers);
  CheckOwnedOptions(vm, kMeasurePart, measures);
  const int neutral_choices = Given(vm, "neutral-frame") + Given(vm, "neutral-time") + Given(vm, "neutral-landmarks");
  if (neutral_choices > 1)
    throw Error(ErrorKind::kUsage, "give at most one of --neutral-frame, --neutral-time, --neutral-landmarks");
  if (Given(vm, "neutral-window") && neutral_choices > 0)
    throw Error(ErrorKind::kUsage, "--neutral-window is for the automatic neutral face; it conflicts with the neutral given");
  CheckInputOptions(vm);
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

}  // namespace hemiface::cli
