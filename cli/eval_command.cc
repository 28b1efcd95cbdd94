// `hemiface eval --tracker T [--model M] --images DIR --out OUT`: landmark accuracy of a
// tracker on annotated photos (NAME.jpg with NAME.pts), each tracked as a still.
//
// NME convention (written into summary.json): mean point-to-point distance between the
// tracker's and the ground truth's points, divided by the ground truth's distance between the
// outer eye corners (iBUG points 36 and 45, 0-based); a failure is NME > 0.08. Photos where
// the tracker finds no face are counted as misses, not scored.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cli/commands.h"
#include "cli/json_file.h"
#include "cli/measure_options.h"
#include "cli/option_parsing.h"
#include "cli/report.h"
#include "framework/io/opencv_io.h"
#include "framework/io/pts_io.h"
#include "framework/stats/descriptive.h"
#include "framework/util/errors.h"
#include "framework/util/time_format.h"
#include "framework/util/version.h"

namespace hemiface::cli {
namespace fs = std::filesystem;
namespace {

constexpr double kFailureNme = 0.08;
constexpr double kCurveMax = 0.15, kCurveStep = 0.0025;

std::string Number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g", v);
  return buffer;
}

po::options_description EvalOptions(MeasureSettings* s) {
  po::options_description general("General");
  general.add_options()
      ("help,h", "show this help")
      ("images,i", po::value(&s->input), "folder of photos, each with a .pts file of the same name (300-W, 1-based)")
      ("out,o", po::value(&s->out), "output folder (required): eval.csv, curve.csv, summary.json, plots")
      ("tracker,t", po::value(&s->tracker)->default_value("dlib"), "tracker (see 'hemiface list')")
      ("overwrite", po::bool_switch(&s->overwrite), "replace results already in the output folder");
  po::options_description options;
  options.add(general).add(TrackerAndMeasureOptions(s, /*model_option=*/true));
  return options;
}

// What the tracker scored on the photos.
struct Scores {
  std::vector<double> nme;         // of each photo with a face, in order
  std::vector<double> region_sum;  // per region of the scheme: the sum of the photos' NME
  int misses = 0;                  // photos without a face
  double seconds = 0;              // in the tracker
};

// Tracks each photo as a still and scores it against its .pts; writes each photo's row of
// eval.csv to `csv_path`.
Scores ScorePhotos(const std::vector<AnnotatedImage>& photos, Tracker* tracker, const std::vector<std::string>& regions,
                   const std::string& csv_path) {
  const LandmarkScheme& scheme = tracker->scheme();
  std::ofstream csv(csv_path);
  csv << "image,success,nme";
  for (const std::string& r : regions) csv << ",nme_" << r;
  csv << ",message\n";
  Scores scores;
  scores.region_sum.assign(regions.size(), 0);
  for (const auto& [image_path, pts_path] : photos) {
    const Points truth = ReadPts(pts_path, scheme.num_points);
    Frame frame;
    frame.image = ReadImageFile(image_path);
    if (frame.image.empty()) throw Error(ErrorKind::kInput, "cannot read image '" + image_path + "'");
    frame.index = static_cast<int64_t>(scores.nme.size()) + scores.misses;
    frame.source_name = fs::path(image_path).filename().string();
    frame.starts_sequence = true;
    const auto start = std::chrono::steady_clock::now();
    const TrackResult r = tracker->Track(frame);
    scores.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    csv << frame.source_name << "," << (r.success ? 1 : 0);
    if (!r.success) {
      ++scores.misses;
      csv << ",";
      for (size_t g = 0; g < regions.size(); ++g) csv << ",";
      csv << "," << r.message << "\n";
      continue;
    }
    const double iod = (truth.row(scheme.normalisation_a) - truth.row(scheme.normalisation_b)).norm();
    const Eigen::VectorXd error = (r.landmarks.points - truth).rowwise().norm() / iod;
    scores.nme.push_back(error.mean());
    csv << "," << Number(scores.nme.back());
    for (size_t g = 0; g < regions.size(); ++g) {
      double sum = 0;
      for (int p : scheme.regions.at(regions[g])) sum += error(p);
      const double region = sum / static_cast<double>(scheme.regions.at(regions[g]).size());
      scores.region_sum[g] += region;
      csv << "," << Number(region);
    }
    csv << ",\n";
  }
  if (!csv.flush()) throw Error(ErrorKind::kOutput, "cannot write '" + csv_path + "'");
  return scores;
}

// The cumulative error distribution, the share of scored photos with NME at most each
// threshold, into `curve_path` (for gnuplot) and `curve_csv_path`. `sorted`: the NMEs, sorted.
void WriteCurve(const std::vector<double>& sorted, const std::string& curve_path, const std::string& curve_csv_path) {
  std::ofstream curve(curve_path), curve_csv(curve_csv_path);
  curve << "# nme\tshare_of_scored_faces\n";
  curve_csv << "nme,share_of_scored_faces\n";
  for (int k = 0; k * kCurveStep <= kCurveMax + 1e-12; ++k) {
    const double t = k * kCurveStep;
    const double share = sorted.empty() ? 0.0
                                        : static_cast<double>(std::upper_bound(sorted.begin(), sorted.end(), t) - sorted.begin()) /
                                              static_cast<double>(sorted.size());
    curve << Number(t) << "\t" << Number(share) << "\n";
    curve_csv << Number(t) << "," << Number(share) << "\n";
  }
  if (!curve.flush() || !curve_csv.flush()) throw Error(ErrorKind::kOutput, "cannot write '" + curve_csv_path + "'");
}

// plots/cumulative_error.png and .svg of plots/curve.tsv (RunGnuplot).
void PlotCurve(const std::string& tracker, const fs::path& plots_dir, ReportResult* plots, std::vector<std::string>* notes) {
  RunGnuplot({{"cumulative_error", "set title " + std::string("'Cumulative error distribution: ") + tracker + "'\n" +
                                       "set xlabel 'NME (/ outer-eye-corner distance)'\nset ylabel 'share of faces'\n"
                                       "set yrange [0:1]\nset xrange [0:" + Number(kCurveMax) +
                                       "]\nplot 'curve.tsv' using 1:2 with lines lw 2 title " + "'" + tracker + "'"}},
             plots_dir.string(), plots, notes);
}

// summary.json without the scores: the photos, the tracker, every option, the NME convention.
nlohmann::json EvalSummary(const MeasureSettings& s, const Tracker& tracker, size_t photos, int without_pts,
                           const nlohmann::json& options) {
  const LandmarkScheme& scheme = tracker.scheme();
  nlohmann::json summary;
  summary["hemiface_version"] = kVersion;
  summary["command"] = "eval";
  summary["created"] = NowIso8601();
  summary["images"] = {{"folder", s.input}, {"annotated", photos}, {"without_pts", without_pts}};
  summary["tracker"] = {{"name", s.tracker}, {"settings", tracker.Describe()}};
  summary["options"] = options;
  summary["convention"] =
      "NME = mean point-to-point distance / the ground truth's distance between points " + std::to_string(scheme.normalisation_a) +
      " and " + std::to_string(scheme.normalisation_b) + " (0-based; iBUG 68: the outer eye corners); failure = NME > 0.08; "
      "photos without a detected face are misses, not scored";
  return summary;
}

// summary.json's scores: the NME's statistics, the failure rate and the regions' mean NME
// (none without a scored photo), and the time per photo.
void AddScores(const Scores& scores, const std::vector<double>& sorted, const std::vector<std::string>& regions, size_t photos,
               nlohmann::json* summary) {
  const std::vector<double>& nme = scores.nme;
  const int failures = static_cast<int>(std::count_if(nme.begin(), nme.end(), [](double e) { return e > kFailureNme; }));
  (*summary)["scored"] = nme.size();
  (*summary)["misses"] = scores.misses;
  if (!nme.empty()) {
    double mean = 0;
    for (double e : nme) mean += e;
    mean /= static_cast<double>(nme.size());
    (*summary)["nme"] = {{"mean", mean}, {"median", Percentile(sorted, 0.5)}, {"p90", Percentile(sorted, 0.9)}, {"max", sorted.back()}};
    (*summary)["failure_rate"] = static_cast<double>(failures) / static_cast<double>(nme.size());
    (*summary)["regions"] = nlohmann::json::object();
    for (size_t g = 0; g < regions.size(); ++g)
      (*summary)["regions"][regions[g]] = scores.region_sum[g] / static_cast<double>(nme.size());
  }
  (*summary)["ms_per_photo"] = 1000.0 * scores.seconds / static_cast<double>(photos);
}

}  // namespace

int RunEval(const std::vector<std::string>& args) {
  MeasureSettings s;
  const po::options_description options = EvalOptions(&s);
  po::variables_map vm;
  ParseStrict("eval", args, options, po::positional_options_description(), &vm);
  if (vm.count("help")) {
    std::cout << "usage: hemiface eval --tracker T [--model M] --images DIR --out OUT\n\n"
                 "Tracks every photo of DIR that has a .pts beside it, as a still, and scores the landmarks:\n"
                 "NME = mean point error / the ground truth's outer-eye-corner distance (iBUG 36-45);\n"
                 "failure = NME > 0.08; photos without a detected face are counted, not scored.\n"
              << options << "\n";
    return 0;
  }
  if (s.input.empty()) throw Error(ErrorKind::kUsage, "missing --images DIR (see 'hemiface eval --help')");
  if (s.out.empty()) throw Error(ErrorKind::kUsage, "missing --out OUT (see 'hemiface eval --help')");
  TrackerRegistry trackers("tracker");
  RegisterBuiltinTrackers(&trackers);
  const TrackerRegistry::Entry& entry = trackers.Get(s.tracker);
  CheckOptionConflicts(vm, {s.tracker}, {});
  ShareDetectionOptions(&s);
  if (!fs::is_directory(s.input)) throw Error(ErrorKind::kInput, "--images '" + s.input + "' is not a folder");
  const std::unique_ptr<Tracker> tracker = entry.create(s.tracker_config);
  const LandmarkScheme& scheme = tracker->scheme();
  if (scheme.normalisation_a < 0) throw Error(ErrorKind::kUsage, "the tracker's scheme has no normalisation points");

  int without_pts = 0;
  const std::vector<AnnotatedImage> photos = ListAnnotatedImages(s.input, &without_pts);
  if (photos.empty())
    throw Error(ErrorKind::kData, "--images '" + s.input + "' has no photo with a .pts file beside it (NAME.jpg and NAME.pts)");
  const std::string csv_path = (fs::path(s.out) / "eval.csv").string();
  const std::string summary_path = (fs::path(s.out) / "summary.json").string();
  if (!s.overwrite && (fs::exists(csv_path) || fs::exists(summary_path)))
    throw Error(ErrorKind::kOutput, "output folder '" + s.out + "' already holds results; pass --overwrite to replace them");
  std::error_code ec;
  fs::create_directories(s.out, ec);
  if (ec || !fs::is_directory(s.out)) throw Error(ErrorKind::kOutput, "cannot create output folder '" + s.out + "'");

  const std::vector<std::string> regions = scheme.RegionNames();
  const Scores scores = ScorePhotos(photos, tracker.get(), regions, csv_path);

  std::vector<double> sorted = scores.nme;
  std::sort(sorted.begin(), sorted.end());
  const fs::path plots_dir = fs::path(s.out) / "plots";
  fs::create_directories(plots_dir, ec);
  const std::string curve_csv_path = (fs::path(s.out) / "curve.csv").string();
  WriteCurve(sorted, (plots_dir / "curve.tsv").string(), curve_csv_path);
  ReportResult plots;
  std::vector<std::string> notes;
  PlotCurve(s.tracker, plots_dir, &plots, &notes);

  nlohmann::json summary = EvalSummary(s, *tracker, photos.size(), without_pts, OptionsToJson(options, vm));
  AddScores(scores, sorted, regions, photos.size(), &summary);
  summary["plots"] = plots.plots;
  if (!notes.empty()) summary["plot_notes"] = notes;
  WriteJsonFile(summary, summary_path);

  std::printf("%s on %zu annotated photos (%d without .pts skipped): %zu scored, %d without a face\n", s.tracker.c_str(), photos.size(),
              without_pts, scores.nme.size(), scores.misses);
  if (!scores.nme.empty())
    std::printf("NME mean %.4f, median %.4f; failure rate (NME > 0.08) %.1f%%; %.1f ms per photo\n",
                summary["nme"]["mean"].get<double>(), summary["nme"]["median"].get<double>(),
                100.0 * summary["failure_rate"].get<double>(), summary["ms_per_photo"].get<double>());
  std::cout << "results: " << csv_path << "\n         " << summary_path << "\n         " << curve_csv_path
            << "\n";
  for (const std::string& note : notes) std::cerr << "hemiface: eval: " << note << "\n";
  return 0;
}

}  // namespace hemiface::cli
