#include "cli/study_analysis.h"

#include <cmath>
#include <filesystem>
#include <map>

#include "cli/json_file.h"
#include "framework/geometry/landmark_scheme.h"
#include "framework/stats/study_statistics.h"
#include "framework/stats/symmetry_anova.h"
#include "framework/util/csv.h"
#include "framework/util/errors.h"

namespace hemiface::cli {
namespace fs = std::filesystem;
namespace {

constexpr double kPi = 3.14159265358979323846;

// What the analysis reads of one video's frames.csv.
struct VideoFrames {
  std::vector<Points> landmarks;    // tracked frames within the yaw limit (all tracked without pose)
  std::vector<double> laterality;   // movement_laterality of the frames that have one
};

VideoFrames ReadVideoFrames(const std::string& path, int points) {
  CsvReader reader(path);
  const int success = reader.Column("success");
  const int yaw = reader.Column("pose_Ry");
  const int laterality = reader.Column("movement_laterality");
  std::vector<int> x(points), y(points);
  for (int p = 0; p < points; ++p) {
    x[p] = reader.Column("x_" + std::to_string(p));
    y[p] = reader.Column("y_" + std::to_string(p));
    if (x[p] < 0 || y[p] < 0) throw Error(ErrorKind::kData, "'" + path + "' has no column x_/y_" + std::to_string(p));
  }
  VideoFrames frames;
  std::vector<std::string> fields;
  double value = 0;
  while (reader.Next(&fields)) {
    auto number = [&](int column, double* v) {
      return column >= 0 && column < static_cast<int>(fields.size()) && ParseFiniteDouble(fields[column], v);
    };
    if (number(laterality, &value)) frames.laterality.push_back(value);
    if (!number(success, &value) || value != 1) continue;
    if (yaw >= 0 && !(number(yaw, &value) && std::abs(value) * 180 / kPi <= kAnovaMaxYawDeg)) continue;
    Points shape(points, 2);
    bool ok = true;
    for (int p = 0; p < points && ok; ++p) ok = number(x[p], &shape(p, 0)) && number(y[p], &shape(p, 1));
    if (ok) frames.landmarks.push_back(shape);
  }
  return frames;
}

nlohmann::json Anova(const std::vector<std::string>& subjects, const std::map<std::string, std::vector<Points>>& shapes,
                     const LandmarkScheme& scheme, std::vector<std::string>* notes) {
  std::vector<std::string> used;
  size_t replicates = kAnovaMaxReplicates;
  for (const std::string& subject : subjects) {
    const size_t n = shapes.count(subject) ? shapes.at(subject).size() : 0;
    if (n < 2) {
      notes->push_back("ANOVA: subject '" + subject + "' left out: " + std::to_string(n) + " usable frames (2 needed)");
      continue;
    }
    used.push_back(subject);
    replicates = std::min(replicates, n);
  }
  if (used.size() < 2) {
    notes->push_back("ANOVA: needs at least 2 subjects with 2 usable frames each");
    return nullptr;
  }
  std::vector<SymmetryObservation> observations;
  for (size_t i = 0; i < used.size(); ++i) {
    const std::vector<Points>& all = shapes.at(used[i]);
    for (size_t r = 0; r < replicates; ++r) {
      // Evenly spaced over the subject's frames (all its videos, in manifest order).
      const size_t k = replicates == 1 ? 0 : r * (all.size() - 1) / (replicates - 1);
      observations.push_back({static_cast<int>(i), static_cast<int>(r), all[k]});
    }
  }
  nlohmann::json result = ToJson(ProcrustesAnovaOfObjectSymmetry(observations, scheme.MirrorPartners()));
  result["subjects"] = used;
  result["replicates_per_subject"] = replicates;
  result["replicates_are"] = "frames, evenly spaced over the subject's tracked frames" +
                             std::string(" within ") + std::to_string(static_cast<int>(kAnovaMaxYawDeg)) +
                             " deg of frontal yaw where the pose step ran";
  result.erase("consensus");
  return result;
}

}  // namespace

nlohmann::json AnalyseStudy(const Manifest& manifest, const std::vector<RowOutcome>& outcomes, const std::string& dir) {
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  std::vector<std::string> notes, subjects;
  std::map<std::string, std::vector<Points>> shapes;
  std::map<std::string, std::vector<double>> laterality;
  std::vector<ConditionValue> asymmetry_means, laterality_means;
  bool all_ibug68 = true;
  for (size_t r = 0; r < manifest.rows.size(); ++r) {
    if (outcomes[r].state != "complete") continue;
    const ManifestRow& row = manifest.rows[r];
    const fs::path folder = fs::path(dir) / row.folder();
    const nlohmann::json summary = ReadJsonFile((folder / "summary.json").string());
    if (std::find(subjects.begin(), subjects.end(), row.subject) == subjects.end()) subjects.push_back(row.subject);
    const nlohmann::json statistics = summary.value("statistics", nlohmann::json::object());
    for (const auto& [column, means] : {std::pair{"procrustes_asym", &asymmetry_means}, {"movement_laterality", &laterality_means}}) {
      const nlohmann::json stats = statistics.value(column, nlohmann::json::object());
      if (stats.contains("mean") && stats["mean"].is_number())
        means->push_back({row.subject, row.condition, stats["mean"].get<double>()});
    }
    if (summary["tracker"].value("scheme", "") != "ibug68") {
      all_ibug68 = false;
      continue;
    }
    VideoFrames frames = ReadVideoFrames((folder / "frames.csv").string(), scheme.num_points);
    auto& subject_shapes = shapes[row.subject];
    subject_shapes.insert(subject_shapes.end(), frames.landmarks.begin(), frames.landmarks.end());
    auto& subject_laterality = laterality[row.subject];
    subject_laterality.insert(subject_laterality.end(), frames.laterality.begin(), frames.laterality.end());
  }
  nlohmann::json study = {{"rows_analysed", std::count_if(outcomes.begin(), outcomes.end(),
                                                          [](const RowOutcome& o) { return o.state == "complete"; })}};
  if (!all_ibug68) notes.push_back("ANOVA and laterality: only the rows with the ibug68 scheme");
  study["procrustes_anova"] = Anova(subjects, shapes, scheme, &notes);

  std::vector<SubjectSeries> series;
  for (const std::string& subject : subjects)
    if (laterality[subject].size() >= 2) series.push_back({subject, laterality[subject]});
  if (series.empty()) {
    notes.push_back("directional asymmetry: no movement_laterality values (run the movement measure: -m movement)");
    study["directional_asymmetry"] = nullptr;
  } else {
    study["directional_asymmetry"] = ToJson(SummariseDirectionalAsymmetry(series));
    study["directional_asymmetry"]["column"] = "movement_laterality (> 0: the subject's left side moves more)";
  }
  study["conditions"] = nlohmann::json::object();
  for (const auto& [column, means] : {std::pair{"procrustes_asym", &asymmetry_means}, {"movement_laterality", &laterality_means}})
    if (!means->empty()) study["conditions"][column] = ToJson(CompareConditions(*means));
  study["notes"] = notes;
  WriteJsonFile(study, (fs::path(dir) / "study.json").string());
  return study;
}

}  // namespace hemiface::cli
