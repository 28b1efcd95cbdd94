// hemiface_pose_bench MEASURE_DIR [--identity-modes K] [--identity-prior W] [--noise-mm S]
//     [--expression-sd S] [--expressions all|A,B,...] [--contour-weight W]
//     [--identity-contour-weight W] [--estimate-contour-weight 0|1] [--identity-expressions 0|1]
//     [--symmetric-identity 0|1] [--max-iterations N] [--focal-length PX]
//     [--contour-radius-scale S] [--contour circle|strip] [--strip-softness MM] [--truth TRUTH_CSV]
//     [--tracker-bias auto|none|dlib68] [--turn-calibration all|jaw|none]
//     [--turn-max-expression W] [--dump FILE]
//
// The pose step on a real video's landmarks (the frames.csv and summary.json that `hemiface
// measure` wrote in MEASURE_DIR): the identity fitted on the first 3 s, as `measure` does,
// then every tracked frame fitted in order, warm-started from the previous one, with the
// stage's defaults unless options change them (for exploring). Prints the time per frame of
// the pose step alone and how far the asymmetry still follows the head's turn:
// Pearson r of |yaw| with procrustes_asym in the image and pose-corrected, and the mean
// asymmetry of the most-turned quarter of frames over the least-turned quarter, by the
// fitted pose_Ry and by a 2-D proxy that needs no pose fit (the nose tip's offset from the
// midpoint of the outer eye corners along the eye line, over their distance), plus r(proxy,
// pose_Ry) as a sign check (negative: the proxy is negative when the subject turns to their
// own right). Also for the 51 inner points (no jaw contour). --truth: a phantom's truth.csv,
// for Pearson and slope against its injected asymmetry; --dump: per frame, the yaw and the
// frontal points over their inter-ocular distance; --contour-radius-scale: every jaw circle
// scaled about its frontal outline point; --tracker-bias: as measure's (auto: the pretrained
// dlib model's table when summary.json says the landmarks are its); --turn-calibration and
// --turn-max-expression: the stage's turn calibration (HeadPoseStageOptions). Asserts nothing.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <numeric>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/machine.h"
#include "framework/io/frames_table.h"
#include "framework/pose/head_pose_stage.h"
#include "framework/pose/tracker_pose_bias.h"
#include "framework/stats/descriptive.h"
#include "framework/util/errors.h"
#include "framework/util/time_format.h"
#include "measures/procrustes_asymmetry.h"

namespace {

using Clock = std::chrono::steady_clock;
using namespace hemiface;

double Asymmetry(Measure& measure, const Points& points) {
  TrackResult track;
  track.success = true;
  track.landmarks = Landmarks::AllVisible(points);
  const MeasureResult r = measure.Compute(Frame(), track);
  return r.valid ? r.values[1] : std::nan("");
}

// The 2-D yaw proxy: the nose tip's offset from the outer eye corners' midpoint along the eye
// line, over their distance (negative when the subject turns to their own right).
double NoseOffset(const Points& p) {
  const Eigen::Vector2d eye = p.row(45).transpose() - p.row(36).transpose();
  const Eigen::Vector2d mid = 0.5 * (p.row(45) + p.row(36)).transpose();
  return (p.row(30).transpose() - mid).dot(eye) / eye.squaredNorm();
}

// Mean of `values` over the quarter of frames with the largest |turn| / the smallest.
double QuarterRatio(const std::vector<double>& turn, const std::vector<double>& values) {
  std::vector<size_t> order(turn.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return std::abs(turn[a]) < std::abs(turn[b]); });
  const size_t q = order.size() / 4;
  double low = 0, high = 0;
  for (size_t k = 0; k < q; ++k) {
    low += values[order[k]];
    high += values[order[order.size() - 1 - k]];
  }
  return high / low;
}

std::vector<double> Abs(std::vector<double> v) {
  for (double& x : v) x = std::abs(x);
  return v;
}

int Run(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: hemiface_pose_bench MEASURE_DIR [options: see the source's header]\n";
    return 2;
  }
  const std::string dir = argv[1], path = dir + "/frames.csv";
  std::ifstream summary_file(dir + "/summary.json");
  if (!summary_file) throw Error(ErrorKind::kInput, "no summary.json in '" + dir + "'");
  const nlohmann::json summary = nlohmann::json::parse(summary_file);
  const int width = summary["input"]["width"].get<int>(), height = summary["input"]["height"].get<int>();
  const double fps = summary["input"]["fps"].get<double>();
  HeadPoseStageOptions options;
  std::string dump;
  double radius_scale = 1;
  std::string truth_path;
  std::string tracker_bias = "auto";
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    const double value = std::atof(argv[i + 1]);
    if (key == "--contour-radius-scale") {
      radius_scale = value;
      continue;
    }
    if (key == "--expressions") {
      std::string list = argv[i + 1];
      options.fit.expressions.clear();
      if (list == "all") continue;
      for (size_t start = 0; start < list.size();) {
        const size_t comma = std::min(list.find(',', start), list.size());
        options.fit.expressions.push_back(list.substr(start, comma - start));
        start = comma + 1;
      }
      continue;
    }
    if (key == "--truth") {
      truth_path = argv[i + 1];
      continue;
    }
    if (key == "--dump") {
      dump = argv[i + 1];
      continue;
    }
    if (key == "--tracker-bias") {
      tracker_bias = argv[i + 1];
      continue;
    }
    if (key == "--turn-calibration") {
      options.turn_calibration = argv[i + 1];
      continue;
    }
    if (key == "--contour") {
      options.fit.contour_model = argv[i + 1];
      continue;
    }
    if (key == "--identity-modes") options.fit.identity_modes = static_cast<int>(value);
    else if (key == "--noise-mm") options.fit.noise_mm = value;
    else if (key == "--focal-length") options.focal_length_px = value;
    else if (key == "--identity-prior") options.fit.identity_prior_per_frame = value;
    else if (key == "--expression-sd") options.fit.expression_sd = value;
    else if (key == "--contour-weight") options.fit.contour_weight = value;
    else if (key == "--identity-contour-weight") options.fit.identity_contour_weight = value;
    else if (key == "--estimate-contour-weight") options.fit.estimate_contour_weight = value != 0;
    else if (key == "--identity-expressions") options.fit.identity_expressions = value != 0;
    else if (key == "--symmetric-identity") options.fit.symmetric_identity = value != 0;
    else if (key == "--max-iterations") options.fit.max_iterations = static_cast<int>(value);
    else if (key == "--turn-max-expression") options.turn_calibration_max_expression = value;
    else if (key == "--strip-softness") options.fit.strip_softness_mm = value;
    else throw Error(ErrorKind::kUsage, "unknown option " + key);
  }
  options.max_yaw_deg = 90;
  if (tracker_bias == "auto")
    options.tracker_bias = BuiltinTrackerPoseBias(summary["tracker"].value("name", std::string()),
                                                  summary["tracker"].value("settings", nlohmann::json()));
  else if (tracker_bias == "dlib68")
    options.tracker_bias = &BuiltinDlib68PoseBias();
  else if (tracker_bias != "none")
    throw Error(ErrorKind::kUsage, "--tracker-bias: expected auto, none or dlib68");
  const FramesTable table = ReadFramesCsv(path);
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  ProcrustesAsymmetryOptions inner_options;
  inner_options.regions = {"brows", "eyes", "nose", "mouth"};
  auto all = CreateProcrustesAsymmetry({}, scheme), inner = CreateProcrustesAsymmetry(inner_options, scheme);

  FaceModel3d model = BuiltinFaceModel3d();
  // Each contour circle scaled about its frontal outline point (which stays where it is).
  for (ContourCircle& c : model.contour) {
    const Eigen::Vector3d outline = c.centre_offset + c.radius * c.outward;
    c.radius *= radius_scale;
    c.centre_offset = outline - c.radius * c.outward;
  }
  HeadPoseStage stage(model, options, width, height);
  // The identity frames: the tracked ones of the first 3 s (frame / fps, as measure's timestamps).
  std::vector<Landmarks> first;
  for (size_t r = 0; r < table.frame.size(); ++r)
    if (table.success[r] && static_cast<double>(table.frame[r]) / fps < 3.0 - 1e-9)
      first.push_back(Landmarks::AllVisible(table.landmarks[r]));
  const Clock::time_point identity_start = Clock::now();
  const int used = stage.FitIdentity(first);
  const double identity_s = std::chrono::duration<double>(Clock::now() - identity_start).count();

  std::vector<double> yaw, proxy, image_all, corrected_all, image_inner, corrected_inner, injected;
  std::vector<double> truth;  // injected_asym by frame, from a phantom's truth.csv
  if (!truth_path.empty()) {
    std::ifstream in(truth_path);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) truth.push_back(std::atof(line.substr(line.rfind(',') + 1).c_str()));
  }
  std::FILE* dump_file = dump.empty() ? nullptr : std::fopen(dump.c_str(), "w");
  int64_t tracked = 0, fitted = 0;
  double fit_s = 0;
  double residual2[2] = {};  // summed per frame: inner points, jaw
  for (size_t r = 0; r < table.frame.size(); ++r) {
    Frame frame;
    frame.index = table.frame[r];
    frame.starts_sequence = r == 0;
    TrackResult track;
    track.success = table.success[r];
    if (track.success) track.landmarks = Landmarks::AllVisible(table.landmarks[r]);
    const Clock::time_point start = Clock::now();
    stage.Process(frame, &track);
    fit_s += std::chrono::duration<double>(Clock::now() - start).count();
    if (!track.success) continue;
    ++tracked;
    if (!track.pose || !track.pose->success) continue;
    ++fitted;
    const Points& p = track.landmarks.points;
    for (int i = 0; i < 68; ++i) {  // RMS residual over the IOD: the inner points and the jaw's
      const Eigen::Vector2d q = stage.camera().Project(track.pose->points_mm.row(i).transpose());
      residual2[i < 17 ? 1 : 0] += (p.row(i).transpose() - q).squaredNorm() / (p.row(45) - p.row(36)).squaredNorm() / (i < 17 ? 17 : 51);
    }
    proxy.push_back(NoseOffset(p));
    yaw.push_back(track.pose->euler.y());
    if (!truth.empty()) injected.push_back(truth.at(static_cast<size_t>(frame.index)));
    image_all.push_back(Asymmetry(*all, p));
    corrected_all.push_back(Asymmetry(*all, track.pose->frontal));
    image_inner.push_back(Asymmetry(*inner, p));
    corrected_inner.push_back(Asymmetry(*inner, track.pose->frontal));
    if (dump_file) {
      // frame, yaw, then the frontal points over their outer-eye-corner distance, centred on
      // the eye-corner midpoint, then pitch and roll (radians), then the fitted expression
      // weights (HeadPoseFitter::expression_names' order).
      const Points& f = track.pose->frontal;
      const double iod = (f.row(45) - f.row(36)).norm();
      const Eigen::RowVector2d c = 0.5 * (f.row(45) + f.row(36));
      std::fprintf(dump_file, "%lld %.5f", static_cast<long long>(frame.index), yaw.back());
      for (int i = 0; i < f.rows(); ++i) std::fprintf(dump_file, " %.5f %.5f", (f(i, 0) - c(0)) / iod, (f(i, 1) - c(1)) / iod);
      std::fprintf(dump_file, " %.5f %.5f", track.pose->euler.x(), track.pose->euler.z());
      for (Eigen::Index k = 0; k < track.pose->expression.size(); ++k) std::fprintf(dump_file, " %.3f", track.pose->expression(k));
      std::fprintf(dump_file, "\n");
    }
  }
  if (dump_file) std::fclose(dump_file);
  if (fitted < 2)
    throw Error(ErrorKind::kData, "'" + path + "': " + std::to_string(fitted) + " of " + std::to_string(table.frame.size()) +
                                      " frames have a pose fit; nothing to measure");
  std::vector<double> abs_yaw = Abs(yaw), abs_proxy = Abs(proxy);
  std::vector<double> sorted = abs_yaw;
  std::sort(sorted.begin(), sorted.end());
  std::cout << "hemiface pose bench\n"
            << "date: " << NowIso8601() << "\n"
            << "machine: " << bench::CpuModel() << ", " << bench::UsableCpus() << " cpus\n"
            << "landmarks: " << path << " (" << width << "x" << height << "), " << table.frame.size() << " frames, "
            << tracked << " tracked, " << fitted << " fitted\n"
            << "identity: " << used << " frames of the first 3 s, weights norm " << bench::Fixed(stage.Describe()["identity"]["weights"].size() ? Eigen::Map<const Eigen::VectorXd>(stage.Describe()["identity"]["weights"].get<std::vector<double>>().data(), stage.Describe()["identity"]["weights"].size()).norm() : 0.0, 2) << ", " << bench::Fixed(1000 * identity_s, 1) << " ms\n"
            << "tracker bias removed: " << (options.tracker_bias ? options.tracker_bias->name : std::string("none")) << "\n"
            << "turn calibration: " << (stage.RunCounts().contains("turn_calibration") ? stage.RunCounts()["turn_calibration"]["frames"].dump() + " frames in its slopes" : std::string("none")) << "\n"
            << "jaw: RMS residual " << bench::Fixed(std::sqrt(residual2[1] / fitted), 4) << " of the IOD against "
            << bench::Fixed(std::sqrt(residual2[0] / fitted), 4) << " for the inner points; weight estimate "
            << (stage.Describe()["fit"]["contour_weight_estimate"].is_number()
                    ? bench::Fixed(stage.Describe()["fit"]["contour_weight_estimate"].get<double>(), 4)
                    : std::string("none")) << ", used "
            << bench::Fixed(stage.Describe()["fit"]["contour_weight"].get<double>(), 3) << "\n"
            << "pose step: " << bench::Fixed(1000 * fit_s / std::max<int64_t>(1, tracked), 3) << " ms per tracked frame\n"
            << "|yaw| deg: median " << bench::Fixed(Percentile(sorted, 0.5) * 57.29578, 1) << ", p95 "
            << bench::Fixed(Percentile(sorted, 0.95) * 57.29578, 1) << ", max " << bench::Fixed(sorted.back() * 57.29578, 1) << "\n"
            << "r(proxy, pose_Ry): " << bench::Fixed(PearsonCorrelation(proxy, yaw), 3) << "\n";
  auto row = [&](const char* name, const std::vector<double>& v) {
    std::cout << name << ": mean " << bench::Fixed(std::accumulate(v.begin(), v.end(), 0.0) / v.size(), 4)
              << "  r(|pose_Ry|) " << bench::Fixed(PearsonCorrelation(abs_yaw, v), 3) << "  quarter ratio "
              << bench::Fixed(QuarterRatio(yaw, v), 2) << "  r(|proxy|) " << bench::Fixed(PearsonCorrelation(abs_proxy, v), 3)
              << "  quarter ratio by proxy " << bench::Fixed(QuarterRatio(proxy, v), 2) << "\n";
  };
  std::cout << "re-fitted here from the landmarks (the stage with this bench's options):\n";
  if (!truth.empty()) {
    for (const auto& [name, v] : {std::pair<const char*, const std::vector<double>*>{"image, all", &image_all},
                                  {"corrected, all", &corrected_all}, {"image, inner", &image_inner},
                                  {"corrected, inner", &corrected_inner}})
    {
      // Over the frames where nothing is injected (a 3-D phantom's neutral turns): the range.
      double low = 1e300, high = -1e300;
      for (size_t k = 0; k < injected.size(); ++k)
        if (injected[k] == 0) {
          low = std::min(low, (*v)[k]);
          high = std::max(high, (*v)[k]);
        }
      std::cout << "against injected_asym, " << name << ": Pearson " << bench::Fixed(PearsonCorrelation(injected, *v), 4)
                << ", slope " << bench::Fixed(LeastSquaresSlope(injected, *v), 3) << "; where 0 is injected: range "
                << bench::Fixed(high - low, 4) << "\n";
    }
  }
  row("procrustes_asym, image, all 68    ", image_all);
  row("procrustes_asym, corrected, all 68", corrected_all);
  row("procrustes_asym, image, inner 51  ", image_inner);
  row("procrustes_asym, corrected, inner ", corrected_inner);
  // What `measure` itself wrote: its pose_Ry and procrustes_asym columns.
  auto column = [&](const std::string& name) -> const std::vector<double>* {
    const auto it = std::find(table.value_columns.begin(), table.value_columns.end(), name);
    return it == table.value_columns.end() ? nullptr : &table.values[static_cast<size_t>(it - table.value_columns.begin())];
  };
  const std::vector<double>*ry = column("pose_Ry"), *asym = column("procrustes_asym"), *asym_image = column("procrustes_asym_image");
  if (ry && asym && asym_image) {
    std::vector<double> yaw_w, proxy_w, corrected_w, image_w;
    for (size_t r = 0; r < table.frame.size(); ++r) {
      if (!std::isfinite((*ry)[r]) || !std::isfinite((*asym)[r])) continue;
      const Points& p = table.landmarks[r];
      proxy_w.push_back(NoseOffset(p));
      yaw_w.push_back((*ry)[r]);
      corrected_w.push_back((*asym)[r]);
      image_w.push_back((*asym_image)[r]);
    }
    abs_yaw = Abs(yaw_w);
    abs_proxy = Abs(proxy_w);
    yaw = yaw_w;
    proxy = proxy_w;
    std::cout << "as measure wrote them (" << yaw_w.size() << " frames with values; r(proxy, pose_Ry) "
              << bench::Fixed(PearsonCorrelation(proxy_w, yaw_w), 3) << "):\n";
    row("procrustes_asym_image             ", image_w);
    row("procrustes_asym (pose-corrected)  ", corrected_w);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const hemiface::Error& e) {
    std::cerr << "hemiface_pose_bench: " << e.what() << "\n";
    return hemiface::ExitCode(e.kind());
  }
}
