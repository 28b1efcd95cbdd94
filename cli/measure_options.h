#pragma once
// The settings of a measure run and their parsing, for `measure`, `batch`, `compare` and
// `eval`: the option groups, which option belongs to which part of a run, their conflicts,
// and the names they resolve to. No run here (cli/measure_run.h).

#include <string>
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
// --no-report, --overlay (batch offers them, but INPUT, --out, --resume and --overlay, as
// manifest columns).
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
// TrackerAndMeasureOptions and PoseOptions (checked); INPUT positional. Returns all the options (for --help and
// summary.json).
po::options_description ParseRunCommand(const std::string& command, const po::options_description& general,
                                        MeasureSettings* s, bool model_option, const std::vector<std::string>& args,
                                        po::variables_map* vm);

// The option groups of the trackers and the measures. `model_option`: whether the single
// --model of measure is offered (compare has one per tracker instead).
po::options_description TrackerAndMeasureOptions(MeasureSettings* s, bool model_option);

// The measures to run: s.measures split, "all" expanded, duplicates dropped, procrustes by
// default; each checked against the registry (Error(kUsage) naming the known ones).
std::vector<std::string> ResolveMeasureNames(const MeasureSettings& s, const MeasureRegistry& measures);

// Tracker options given for none of `trackers`, measure options for none of `measures`,
// and conflicting neutral choices: Error(kUsage).
void CheckOptionConflicts(const po::variables_map& vm, const std::vector<std::string>& trackers,
                          const std::vector<std::string>& measures);

// The face detection options are parsed once (into the dlib options); every other tracker
// that detects gets the same. --model, if given, goes to dlib, aam and asm.
void ShareDetectionOptions(MeasureSettings* s);

// The procrustes measure's options from --procrustes-*: Error(kUsage) for a point that is not
// an integer or a weight that is not REGION=NUMBER.
ProcrustesAsymmetryOptions ProcrustesFromSettings(const MeasureSettings& s);

}  // namespace hemiface::cli
