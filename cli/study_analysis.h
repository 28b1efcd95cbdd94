#pragma once
// The study's statistics that `hemiface batch` writes to DIR/study.json after its tables,
// from the complete rows (framework/stats/symmetry_anova.h, framework/stats/study_statistics.h):
//  - a Procrustes ANOVA of object symmetry of the landmarks: subjects as individuals, frames
//    as replicates (the same number per subject, evenly spaced over all its videos' tracked
//    frames, at most 50; with the pose step only frames within 10 degrees of frontal yaw, as
//    the landmarks are the image's);
//  - per-subject directional asymmetry of movement_laterality (when the movement measure ran):
//    which side moves more, a t-test per subject and a sign test across subjects;
//  - condition contrasts of each video's mean procrustes_asym (and movement_laterality):
//    per condition, and a paired t-test across subjects for each pair of conditions.
// A part the study cannot have (one subject, no movement measure, ...) is left out with a note.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/batch_manifest.h"
#include "cli/study_table.h"

namespace hemiface::cli {

// The frames used as replicates: at most this many per subject, within this yaw when the pose
// step ran.
constexpr int kAnovaMaxReplicates = 50;
constexpr double kAnovaMaxYawDeg = 10.0;

// Computes the statistics and writes DIR/study.json; returns them.
nlohmann::json AnalyseStudy(const Manifest& manifest, const std::vector<RowOutcome>& outcomes, const std::string& dir);

}  // namespace hemiface::cli
