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
// (kOptionTable's owners), and conflicting neutral choices: Error(kUsage).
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
// CheckOptionConflicts knows each tracker's and measure's options, ParseRunCommand those that
// need the pose step, --resume (MayDifferOnResume) those that may change on a resumption, and
// batch those that are its rows' options, name files, or do not make a rerun measure a row
// again.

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

struct OptionRow {
  std::string_view name;  // the long name, without "--"
  OptionPart part;
  std::string_view owners;    // kTrackerPart, kMeasurePart: the trackers or measures it applies to, comma-separated
  bool needs_pose_step;       // refused with --pose-correction none
  bool may_differ_on_resume;  // --resume goes on with another value (or without it)
  BatchUse batch;
  bool names_file;  // batch: a relative name in the manifest is relative to the manifest's folder
};

inline constexpr OptionRow kOptionTable[] = {
    // name                    part          owners          pose   resume batch               file
    {"help",                   kCommandPart, "",             false, true,  kNotRowOption,      false},
    {"input",                  kCommandPart, "",             false, true,  kNotRowOption,      false},
    {"out",                    kCommandPart, "",             false, true,  kNotRowOption,      false},
    {"tracker",                kCommandPart, "",             false, false, kRowOption,         false},
    {"resume",                 kCommandPart, "",             false, true,  kNotRowOption,      false},
    {"checkpoint-interval",    kCommandPart, "",             false, true,  kRowOptionKeepsRow, false},
    {"no-report",              kCommandPart, "",             false, true,  kRowOption,         false},
    {"overlay",                kCommandPart, "",             false, true,  kNotRowOption,      false},
    {"measure",                kRunPart,     "",             false, false, kRowOption,         false},
    {"stills",                 kRunPart,     "",             false, false, kRowOption,         false},
    {"fps",                    kRunPart,     "",             false, false, kRowOption,         false},
    {"overwrite",              kRunPart,     "",             false, true,  kNotRowOption,      false},
    {"quiet",                  kRunPart,     "",             false, true,  kNotRowOption,      false},
    {"model",                  kTrackerPart, "dlib,aam,asm", false, false, kRowOption,         true},
    {"face",                   kTrackerPart, "dlib,aam,asm", false, false, kRowOption,         false},
    {"verify-interval",        kTrackerPart, "dlib,aam,asm", false, false, kRowOption,         false},
    {"detect-upsample",        kTrackerPart, "dlib,aam,asm", false, false, kRowOption,         false},
    {"detect-threshold",       kTrackerPart, "dlib,aam,asm", false, false, kRowOption,         false},
    {"detect-every-frame",     kTrackerPart, "dlib",         false, false, kRowOption,         false},
    {"dlib-box-samples",       kTrackerPart, "dlib",         false, false, kRowOption,         false},
    {"dlib-mirror",            kTrackerPart, "dlib",         false, false, kRowOption,         false},
    {"aam-fitter",             kTrackerPart, "aam",          false, false, kRowOption,         false},
    {"aam-max-residual",       kTrackerPart, "aam",          false, false, kRowOption,         false},
    {"aam-iterations",         kTrackerPart, "aam",          false, false, kRowOption,         false},
    {"asm-max-distance",       kTrackerPart, "asm",          false, false, kRowOption,         false},
    {"asm-iterations",         kTrackerPart, "asm",          false, false, kRowOption,         false},
    {"asm-search",             kTrackerPart, "asm",          false, false, kRowOption,         false},
    {"init",                   kTrackerPart, "aam,asm",      false, false, kRowOption,         false},
    {"landmarks",              kTrackerPart, "replay",       false, false, kRowOption,         true},
    {"scheme",                 kTrackerPart, "replay",       false, false, kRowOption,         false},
    {"procrustes-regions",     kMeasurePart, "procrustes",   false, false, kRowOption,         false},
    {"procrustes-points",      kMeasurePart, "procrustes",   false, false, kRowOption,         false},
    {"procrustes-weight",      kMeasurePart, "procrustes",   false, false, kRowOption,         false},
    {"procrustes-no-midline",  kMeasurePart, "procrustes",   false, false, kRowOption,         false},
    {"texture-pixels-per-iod", kMeasurePart, "texture",      false, false, kRowOption,         false},
    {"texture-no-equalise",    kMeasurePart, "texture",      false, false, kRowOption,         false},
    {"texture-max-angle",      kMeasurePart, "texture",      true,  false, kRowOption,         false},
    {"neutral-frame",          kMeasurePart, "movement",     false, false, kRowOption,         false},
    {"neutral-time",           kMeasurePart, "movement",     false, false, kRowOption,         false},
    {"neutral-landmarks",      kMeasurePart, "movement",     false, false, kRowOption,         true},
    {"neutral-window",         kMeasurePart, "movement",     false, false, kRowOption,         false},
    {"movement-scale",         kMeasurePart, "movement",     false, false, kRowOption,         false},
    {"movement-no-midline",    kMeasurePart, "movement",     false, false, kRowOption,         false},
    {"pose-correction",        kPosePart,    "",             false, false, kRowOption,         false},
    {"max-yaw",                kPosePart,    "",             true,  false, kRowOption,         false},
    {"focal-length",           kPosePart,    "",             true,  false, kRowOption,         false},
    {"image-size",             kPosePart,    "",             true,  false, kRowOption,         false},
    {"write-3d",               kPosePart,    "",             true,  false, kRowOption,         false},
    {"tracker-bias",           kPosePart,    "",             true,  false, kRowOption,         false},
    {"turn-calibration",       kPosePart,    "",             true,  false, kRowOption,         false},
    {"pose-landmarks",         kPosePart,    "",             true,  false, kRowOption,         false},
};

// The table's row of option `name`, or null (an option of another command's own, such as
// compare's --trackers).
const OptionRow* FindOption(std::string_view name);

// Whether option `name` may differ between an interrupted run and its resumption: one not in
// the table may not.
bool MayDifferOnResume(const std::string& name);

}  // namespace hemiface::cli
