#pragma once
// The settings of a measure run and their parsing, for `measure`, `batch`, `compare` and
// `eval`: the option groups, which option belongs to which part of a run, their conflicts,
// and the names they resolve to. No run here (cli/measure_run.h).

#include <string>
#include <string_view>
#include <vector>

#include "backends/builtin_trackers.h"
#include "cli/option_parsing.h"
#include "cli/pose_options.h"
#include "measures/builtin_measures.h"

namespace hemiface::cli {

struct MeasureSettings {
  std::string input, out, tracker, model;
  std::vector<std::string> measures;
  bool stills = false, overwrite = false, quiet = false;
  double folder_fps = 25;
  TrackerConfig tracker_config;
  std::vector<std::string> procrustes_regions, procrustes_points, procrustes_weights;
  bool procrustes_no_midline = false;
  int texture_pixels_per_iod = TextureReflectionOptions().pixels_per_iod;
  bool texture_no_equalise = false;
  double texture_max_angle_deg = TextureReflectionOptions().max_surface_angle_deg;
  int neutral_frame = -1;
  double neutral_time = -1;
  std::string neutral_landmarks;
  double neutral_window = 3.0;
  bool movement_scale = false, movement_no_midline = false;
  PoseSettings pose;
};

// measure's own options: --help, INPUT, --out, --tracker, --resume, --checkpoint-interval,
// --no-report, --overlay (batch offers those kOptionTable says, as manifest columns).
struct MeasureCommandSettings {
  bool no_report = false, resume = false;
  double checkpoint_interval_s = 5;
  std::string overlay_path;
};
po::options_description MeasureCommandOptions(MeasureSettings* s, MeasureCommandSettings* c);

// The options of measure and compare about the run: --measure, --stills, --fps,
// --overwrite, --quiet.
po::options_description RunOptions(MeasureSettings* s);

// Parses a run command's args: its own `general` options, RunOptions,
// TrackerAndMeasureOptions and PoseOptions (checked, and those that need the pose step
// refused with --pose-correction none); INPUT positional. Returns all the options (for --help
// and summary.json).
po::options_description ParseRunCommand(const std::string& command, const po::options_description& general,
                                        MeasureSettings* s, bool model_option, const std::vector<std::string>& args,
                                        po::variables_map* vm);

// The option groups of the trackers and the measures. `model_option`: whether the single
// --model of measure is offered (compare has one per tracker instead).
po::options_description TrackerAndMeasureOptions(MeasureSettings* s, bool model_option);

// The measures to run: s.measures split, "all" expanded, duplicates dropped, procrustes by
// default; each checked against the registry (Error(kUsage) naming the known ones).
std::vector<std::string> ResolveMeasureNames(const MeasureSettings& s, const MeasureRegistry& measures);

// Tracker options given for none of `trackers`, measure options for none of `measures`
// (kOptionTable's owners), conflicting neutral choices, and options that do nothing for the
// input vm's INPUT is (kOptionTable's inputs: --stills on a video file, say): Error(kUsage).
void CheckOptionConflicts(const po::variables_map& vm, const std::vector<std::string>& trackers,
                          const std::vector<std::string>& measures);

// The face detection options are parsed once (into the dlib options); every other tracker
// that detects gets the same. --model, if given, goes to dlib, aam and asm.
void ShareDetectionOptions(MeasureSettings* s);

// The procrustes measure's options from --procrustes-*: Error(kUsage) for a point that is not
// an integer or a weight that is not REGION=NUMBER.
ProcrustesAsymmetryOptions ProcrustesFromSettings(const MeasureSettings& s);

// Which option belongs to which part of a run: one table.
//
// Every option of MeasureCommandOptions, RunOptions, TrackerAndMeasureOptions and PoseOptions
// has one row, in the order they declare them (test cli/measure_options). From it:
// CheckOptionConflicts knows each tracker's and measure's options and those that do nothing
// for an input, ParseRunCommand those that need the pose step, --resume (MayDifferOnResume)
// those that may change on a resumption, and batch those that are its rows' options, name
// files, or do not make a rerun measure a row again.

// The part of a run an option belongs to.
enum OptionPart {
  kCommandPart,  // the command's own (measure's General group): input, output, resuming, report
  kRunPart,      // the run's: the measures, how an image folder is read, the output folder, progress
  kTrackerPart,  // its owners' options: trackers
  kMeasurePart,  // its owners' options: measures
  kPosePart,     // the pose step's
};

// How batch treats a measure option.
enum BatchUse {
  kRowOption,          // on batch's command line or in a manifest column; a change measures a row again
  kRowOptionKeepsRow,  // the same, but a change does not (it cannot change a row's results)
  kNotRowOption,       // batch sets it for each row itself, or has its own
};

// The kinds of input an option does something for (bits).
enum InputKinds : unsigned {
  kVideoInput = 1,          // a video file
  kImageSequenceInput = 2,  // an image folder, a sequence
  kStillsInput = 4,         // an image folder with --stills: each photo detected afresh
  kLandmarkInput = 8,       // with --tracker replay and no --landmarks: INPUT is the landmarks
  kImageFolderInput = kImageSequenceInput | kStillsInput,
  kTrackedInput = kVideoInput | kImageSequenceInput,                // a face tracked from frame to frame
  kTimedInput = kVideoInput | kImageSequenceInput | kLandmarkInput,  // frames with timestamps
  kAnyInput = kVideoInput | kImageSequenceInput | kStillsInput | kLandmarkInput,
};

struct OptionRow {
  std::string_view name;  // the long name, without "--"
  OptionPart part;
  std::string_view owners;    // kTrackerPart, kMeasurePart: the trackers or measures it applies to, comma-separated
  bool needs_pose_step;       // refused with --pose-correction none
  bool may_differ_on_resume;  // --resume goes on with another value (or without it)
  BatchUse batch;
  bool names_file;  // batch: a relative name in the manifest is relative to the manifest's folder
  unsigned inputs;  // InputKinds it does something for; given for another kind of input, refused
};

inline constexpr OptionRow kOptionTable[] = {
    // name                    part          owners          pose   resume batch               file   inputs
    {"help",                   kCommandPart, "",             false, true,  kNotRowOption,      false, kAnyInput},
    {"input",                  kCommandPart, "",             false, true,  kNotRowOption,      false, kAnyInput},
    {"out",                    kCommandPart, "",             false, true,  kNotRowOption,      false, kAnyInput},
    {"tracker",                kCommandPart, "",             false, false, kRowOption,         false, kAnyInput},
    {"resume",                 kCommandPart, "",             false, true,  kNotRowOption,      false, kAnyInput},
    {"checkpoint-interval",    kCommandPart, "",             false, true,  kRowOptionKeepsRow, false, kAnyInput},
    {"no-report",              kCommandPart, "",             false, true,  kRowOption,         false, kAnyInput},
    {"overlay",                kCommandPart, "",             false, true,  kNotRowOption,      false, kAnyInput},
    {"measure",                kRunPart,     "",             false, false, kRowOption,         false, kAnyInput},
    {"stills",                 kRunPart,     "",             false, false, kRowOption,         false, kImageFolderInput},
    {"fps",                    kRunPart,     "",             false, false, kRowOption,         false, kImageSequenceInput},
    {"overwrite",              kRunPart,     "",             false, true,  kNotRowOption,      false, kAnyInput},
    {"quiet",                  kRunPart,     "",             false, true,  kNotRowOption,      false, kAnyInput},
    {"model",                  kTrackerPart, "dlib,aam,asm", false, false, kRowOption,         true,  kAnyInput},
    {"face",                   kTrackerPart, "dlib,aam,asm", false, false, kRowOption,         false, kAnyInput},
    {"verify-interval",        kTrackerPart, "dlib,aam,asm", false, false, kRowOption,         false, kTrackedInput},
    {"detect-upsample",        kTrackerPart, "dlib,aam,asm", false, false, kRowOption,         false, kAnyInput},
    {"detect-threshold",       kTrackerPart, "dlib,aam,asm", false, false, kRowOption,         false, kAnyInput},
    {"detect-every-frame",     kTrackerPart, "dlib",         false, false, kRowOption,         false, kTrackedInput},
    {"dlib-box-samples",       kTrackerPart, "dlib",         false, false, kRowOption,         false, kAnyInput},
    {"dlib-mirror",            kTrackerPart, "dlib",         false, false, kRowOption,         false, kAnyInput},
    {"aam-fitter",             kTrackerPart, "aam",          false, false, kRowOption,         false, kAnyInput},
    {"aam-max-residual",       kTrackerPart, "aam",          false, false, kRowOption,         false, kAnyInput},
    {"aam-iterations",         kTrackerPart, "aam",          false, false, kRowOption,         false, kAnyInput},
    {"asm-max-distance",       kTrackerPart, "asm",          false, false, kRowOption,         false, kAnyInput},
    {"asm-iterations",         kTrackerPart, "asm",          false, false, kRowOption,         false, kAnyInput},
    {"asm-search",             kTrackerPart, "asm",          false, false, kRowOption,         false, kAnyInput},
    {"init",                   kTrackerPart, "aam,asm",      false, false, kRowOption,         false, kAnyInput},
    {"landmarks",              kTrackerPart, "replay",       false, false, kRowOption,         true,  kAnyInput},
    {"scheme",                 kTrackerPart, "replay",       false, false, kRowOption,         false, kAnyInput},
    {"procrustes-regions",     kMeasurePart, "procrustes",   false, false, kRowOption,         false, kAnyInput},
    {"procrustes-points",      kMeasurePart, "procrustes",   false, false, kRowOption,         false, kAnyInput},
    {"procrustes-weight",      kMeasurePart, "procrustes",   false, false, kRowOption,         false, kAnyInput},
    {"procrustes-no-midline",  kMeasurePart, "procrustes",   false, false, kRowOption,         false, kAnyInput},
    {"texture-pixels-per-iod", kMeasurePart, "texture",      false, false, kRowOption,         false, kAnyInput},
    {"texture-no-equalise",    kMeasurePart, "texture",      false, false, kRowOption,         false, kAnyInput},
    {"texture-max-angle",      kMeasurePart, "texture",      true,  false, kRowOption,         false, kAnyInput},
    {"neutral-frame",          kMeasurePart, "movement",     false, false, kRowOption,         false, kAnyInput},
    {"neutral-time",           kMeasurePart, "movement",     false, false, kRowOption,         false, kAnyInput},
    {"neutral-landmarks",      kMeasurePart, "movement",     false, false, kRowOption,         true,  kAnyInput},
    {"neutral-window",         kMeasurePart, "movement",     false, false, kRowOption,         false, kTimedInput},
    {"movement-scale",         kMeasurePart, "movement",     false, false, kRowOption,         false, kAnyInput},
    {"movement-no-midline",    kMeasurePart, "movement",     false, false, kRowOption,         false, kAnyInput},
    {"pose-correction",        kPosePart,    "",             false, false, kRowOption,         false, kAnyInput},
    {"max-yaw",                kPosePart,    "",             true,  false, kRowOption,         false, kAnyInput},
    {"focal-length",           kPosePart,    "",             true,  false, kRowOption,         false, kAnyInput},
    {"image-size",             kPosePart,    "",             true,  false, kRowOption,         false, kAnyInput},
    {"write-3d",               kPosePart,    "",             true,  false, kRowOption,         false, kAnyInput},
    {"tracker-bias",           kPosePart,    "",             true,  false, kRowOption,         false, kAnyInput},
    {"turn-calibration",       kPosePart,    "",             true,  false, kRowOption,         false, kAnyInput},
    {"pose-landmarks",         kPosePart,    "",             true,  false, kRowOption,         false, kAnyInput},
};

// The table's row of option `name`, or null (an option of another command's own, such as
// compare's --trackers).
const OptionRow* FindOption(std::string_view name);

// Whether option `name` may differ between an interrupted run and its resumption: one not in
// the table may not.
bool MayDifferOnResume(const std::string& name);

// INPUT as the command line names it, before it is opened: one of InputKinds, or 0 when that
// cannot be told (no INPUT, one that does not exist, or one that --tracker replay cannot
// replay, which measure refuses in its own words). `replays_input`: --tracker replay without
// --landmarks, INPUT being the landmarks.
unsigned InputKindOf(const std::string& input, bool stills, bool replays_input);

// Whether `path` can be landmarks replayed as INPUT: a .csv file or a folder (of .pts files).
bool IsLandmarkInput(const std::string& path);

}  // namespace hemiface::cli
