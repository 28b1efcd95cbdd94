// `hemiface train --tracker aam|asm|dlib --images DIR --out MODEL`: a model from annotated
// images (NAME.jpg/.png/... with NAME.pts beside it), generic or person-specific (the frames of
// `hemiface select-frames --annotate dlib`). For dlib, a shape predictor in dlib's own format,
// optionally trained on the images' mirrors and one-sided deformations too (--augment, issue 18).

#include <chrono>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "backends/aam/aam_model.h"
#include "backends/asm/asm_model.h"
#include "backends/common/face_detector.h"
#include "backends/dlib/dlib_trainer.h"
#include "cli/commands.h"
#include "cli/json_file.h"
#include "cli/option_parsing.h"
#include "framework/geometry/landmark_scheme.h"
#include "framework/io/opencv_io.h"
#include "framework/io/pts_io.h"
#include "framework/io/video_source.h"
#include "framework/pose/face_mesh_3d.h"
#include "framework/pose/face_model_3d.h"
#include "framework/training/annotation_folder.h"
#include "framework/training/asymmetric_augment.h"
#include "framework/util/errors.h"
#include "framework/util/file_hash.h"
#include "framework/util/time_format.h"
#include "framework/util/version.h"

namespace hemiface::cli {
namespace fs = std::filesystem;

namespace {

struct Settings {
  std::string tracker, images, out;
  bool overwrite = false;
  AamTrainingOptions aam;
  AsmTrainingOptions asm_;
  DlibTrainingOptions dlib;
  std::string augment = "none", face3d;
  std::vector<std::string> augment_shapes;
  AsymmetricAugmentOptions augmentation;
};

// What --augment added to the training images.
struct AugmentationCounts {
  int mirrors = 0, deformations = 0;
  int unfitted_photos = 0;   // photos whose landmarks the 3-D model could not be fitted to (no deformations)
  int outside_image = 0;     // deformations dropped because a landmark left the image
};

// Adds the mirror of every image (--augment mirror, asymmetric) and, for asymmetric,
// s.augmentation.deformations one-sided deformations of it, to `images` and `shapes`.
AugmentationCounts Augment(const Settings& s, const LandmarkScheme& scheme, std::vector<cv::Mat>* images,
                           std::vector<Points>* shapes) {
  AugmentationCounts counts;
  if (s.augment == "none") return counts;
  FaceMesh3d mesh;
  if (s.augment == "asymmetric") {
    mesh = BuiltinFaceMesh3d();
    if (!s.face3d.empty()) AddFace3dExpressions(s.face3d, &mesh);
    std::string error;
    if (!CheckShapesInMesh(s.augmentation, mesh, &error))
      throw Error(ErrorKind::kUsage, error + (s.face3d.empty() ? "; pass --face3d DIR" : ""));
  }
  const size_t photos = images->size();
  for (size_t i = 0; i < photos; ++i) {
    AugmentedFace mirrored = MirroredFace((*images)[i], (*shapes)[i], scheme);
    images->push_back(std::move(mirrored.image));
    shapes->push_back(std::move(mirrored.landmarks));
    ++counts.mirrors;
    if (s.augment != "asymmetric") continue;
    std::vector<AugmentedFace> deformed;
    try {
      deformed = OneSidedDeformations((*images)[i], (*shapes)[i], mesh, BuiltinFaceModel3d(), s.augmentation, i);
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::kData) throw;
      ++counts.unfitted_photos;
    }
    for (AugmentedFace& face : deformed) {
      const Points& p = face.landmarks;
      if ((p.array() < 0).any() || (p.col(0).array() > face.image.cols - 1).any() || (p.col(1).array() > face.image.rows - 1).any()) {
        ++counts.outside_image;
        continue;
      }
      images->push_back(std::move(face.image));
      shapes->push_back(std::move(face.landmarks));
      ++counts.deformations;
    }
  }
  return counts;
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string joined;
  for (const std::string& name : names) joined += (joined.empty() ? "" : ",") + name;
  return joined;
}

// Options of one trainable tracker ("aam-..." for aam) given for another.
void CheckTrackerOptions(const po::variables_map& vm, const std::string& tracker) {
  for (const auto& [name, value] : vm) {
    if (value.defaulted()) continue;
    for (const char* prefix : {"aam-", "asm-", "dlib-"})
      if (name.rfind(prefix, 0) == 0 && tracker + "-" != prefix)
        throw Error(ErrorKind::kUsage, "--" + name + " applies to tracker '" + std::string(prefix, std::strlen(prefix) - 1) +
                                            "', not '" + tracker + "'");
  }
}

// Runs `write(partial)` and renames the .partial file to `out`, so a failed run leaves no half
// model (a failed write's .partial is removed).
template <typename Write>
void WriteThroughPartial(const std::string& out, const Write& write) {
  const std::string partial = out + ".partial";
  std::error_code ec;
  try {
    write(partial);
  } catch (...) {
    fs::remove(partial, ec);
    throw;
  }
  fs::rename(partial, out, ec);
  if (ec) throw Error(ErrorKind::kOutput, "cannot write model '" + out + "': " + ec.message());
}

template <typename Model>
void SaveModel(const Model& model, const std::string& out) {
  WriteThroughPartial(out, [&](const std::string& path) { model.Save(path); });
}

nlohmann::json TrainAam(const std::vector<cv::Mat>& images, const std::vector<Points>& shapes, const LandmarkScheme& scheme,
                        const FaceBoxRelation& relation, const Settings& s, std::string* line) {
  const AamModel model = AamModel::Train(images, shapes, scheme, relation, s.aam);
  SaveModel(model, s.out);
  nlohmann::json levels = nlohmann::json::array();
  for (const AamLevel& level : model.levels())
    levels.push_back({{"reference_size", level.scale},
                      {"texture_pixels", level.num_pixels()},
                      {"texture_values", level.texture_mean.size()},
                      {"texture_modes", level.texture_modes.cols()},
                      {"combined_modes", level.combined_modes.cols()},
                      {"training_residual_median", level.residual_median},
                      {"training_residual_p95", level.residual_p95},
                      {"regression", level.regression.size() > 0}});
  *line = std::to_string(model.shape_model().num_modes()) + " shape modes, " +
          std::to_string(model.levels()[0].texture_modes.cols()) + " texture modes";
  return {{"shape_modes", model.shape_model().num_modes()},
          {"shape_variance_kept", model.shape_model().variance_kept()},
          {"features", model.features()},
          {"levels", levels}};
}

nlohmann::json TrainAsm(const std::vector<cv::Mat>& images, const std::vector<Points>& shapes, const LandmarkScheme& scheme,
                        const FaceBoxRelation& relation, const std::vector<std::optional<FaceBox>>& detections,
                        const Settings& s, std::string* line) {
  const AsmModel model = AsmModel::Train(images, shapes, scheme, relation, s.asm_, detections,
                                         [](const std::string& progress) { std::cerr << "asm: " << progress << "\n"; });
  SaveModel(model, s.out);
  nlohmann::json levels = nlohmann::json::array();
  for (size_t l = 0; l < model.levels().size(); ++l)
    levels.push_back({{"reference_size", model.crop_layout().scale(static_cast<int>(l))},
                      {"training_distance_median", model.levels()[l].distance_median},
                      {"training_distance_p95", model.levels()[l].distance_p95}});
  *line = std::to_string(model.shape_model().num_modes()) + " shape modes, profiles of " +
          std::to_string(model.profile_length()) + " values";
  nlohmann::json summary = {{"shape_modes", model.shape_model().num_modes()},
                            {"shape_variance_kept", model.shape_model().variance_kept()},
                            {"profile_length", model.profile_length()},
                            {"levels", levels},
                            {"fitter", s.asm_.fitter}};
  if (const RegressionSearch* r = model.regression()) {
    const RegressionSearchOptions& o = r->options();
    *line += ", a regression search of " + std::to_string(r->num_stages()) + " stages on " +
             std::to_string(r->num_training_samples()) + " starts";
    summary["regression"] = {{"stages", o.stages},
                             {"box_samples", o.box_samples},
                             {"near_samples", o.near_samples},
                             {"lambda", o.lambda},
                             {"cell_px", o.cell},
                             {"canvas_scale_px", o.canvas_scale},
                             {"seed", o.seed},
                             {"training_samples", r->num_training_samples()},
                             {"detected_faces", std::count_if(detections.begin(), detections.end(), [](const auto& d) { return d.has_value(); })},
                             {"features", r->num_features()},
                             {"last_update_median_px", r->last_update_median()},
                             {"last_update_p95_px", r->last_update_p95()},
                             {"fit_distance_p95", model.distance_reference()},
                             {"fit_distance_note", "95th percentile of the profile distance at the fits of a cascade trained on 4 of "
                                                   "every 5 images, on the 5th: the tracker's yardstick (--asm-max-distance times it)"}};
  }
  return summary;
}

// The dlib tracker hands its predictor the box of its fixed 300-W relation (it has no other),
// so the model is trained on the boxes of that relation.
nlohmann::json TrainDlib(const std::vector<cv::Mat>& images, const std::vector<Points>& shapes, const Settings& s,
                         std::string* line) {
  DlibTrainingSummary summary;
  WriteThroughPartial(s.out, [&](const std::string& path) {
    summary = TrainDlibShapePredictor(images, shapes, FaceBoxRelation(), s.dlib, path);
  });
  std::ostringstream text;
  text << summary.samples << " samples (" << s.dlib.boxes_per_image << " boxes per image), error on the training images "
       << summary.training_error_px << " px";
  *line = text.str();
  return {{"format", "dlib shape_predictor"},
          {"samples", summary.samples},
          {"cascade_depth", s.dlib.cascade_depth},
          {"trees_per_level", s.dlib.trees_per_level},
          {"tree_depth", s.dlib.tree_depth},
          {"oversampling", s.dlib.oversampling},
          {"boxes_per_image", s.dlib.boxes_per_image},
          {"box_jitter", s.dlib.box_jitter},
          {"nu", s.dlib.nu},
          {"feature_pool_size", s.dlib.feature_pool_size},
          {"seed", s.dlib.seed},
          {"training_error_px", summary.training_error_px},
          {"training_error_note", "mean landmark error on the training images themselves (in-sample), sub-pixel, from the landmarks' box"}};
}

po::options_description TrainOptions(Settings* s) {
  // The description is copied into the option, so the string need not outlive it.
  const std::string shapes_help =
      "asymmetric: the one-sided blendshapes drawn from, comma-separated (default: " + JoinNames(DefaultAsymmetricShapes()) + ")";
  po::options_description options("Options");
  options.add_options()
      ("help,h", "show this help")
      ("tracker,t", po::value(&s->tracker), "the kind of model: aam, asm or dlib")
      ("images,i", po::value(&s->images), "folder of images, each with a .pts file of the same name (300-W, 1-based; headerless accepted)")
      ("out,o", po::value(&s->out), "the model file to write (required)")
      ("overwrite", po::bool_switch(&s->overwrite), "replace an existing model file")
      ("shape-variance", po::value(&s->aam.shape.variance_kept)->default_value(s->aam.shape.variance_kept), "share of shape variance the shape modes keep")
      ("aam-texture-variance", po::value(&s->aam.texture_variance_kept)->default_value(s->aam.texture_variance_kept), "share of texture variance the texture modes keep")
      ("aam-combined-variance", po::value(&s->aam.combined_variance_kept)->default_value(s->aam.combined_variance_kept), "share of the combined parameters' variance kept")
      ("aam-reference-size", po::value(&s->aam.reference_size)->default_value(s->aam.reference_size), "RMS size (px) of the model face at the finest level")
      ("aam-levels", po::value(&s->aam.levels)->default_value(s->aam.levels), "pyramid levels")
      ("aam-regression-images", po::value(&s->aam.regression_images)->default_value(s->aam.regression_images), "regression fitter: training faces displaced to learn it (0: no regression fitter)")
      ("aam-features", po::value(&s->aam.features)->default_value(s->aam.features), "the texture: grey (grey levels) or igo (gradient orientations: for generic models; docs/trackers.md)")
      ("asm-reference-size", po::value(&s->asm_.reference_size)->default_value(s->asm_.reference_size), "RMS size (px) of the model face at the finest level")
      ("asm-levels", po::value(&s->asm_.levels)->default_value(s->asm_.levels), "pyramid levels")
      ("asm-profile", po::value(&s->asm_.profile_half_length)->default_value(s->asm_.profile_half_length), "profile half length k: profiles of 2k + 1 values")
      ("asm-fitter", po::value(&s->asm_.fitter)->default_value(s->asm_.fitter), "profiles (search along the contour normals) or regression (a learnt cascade over gradient features: for generic models; docs/trackers.md)")
      ("asm-stages", po::value(&s->asm_.regression.stages)->default_value(s->asm_.regression.stages), "regression: cascade stages")
      ("asm-box-samples", po::value(&s->asm_.regression.box_samples)->default_value(s->asm_.regression.box_samples), "regression: training starts per image around its detector box")
      ("asm-near-samples", po::value(&s->asm_.regression.near_samples)->default_value(s->asm_.regression.near_samples), "regression: training starts per image near its landmarks (as tracking starts)")
      ("asm-lambda", po::value(&s->asm_.regression.lambda)->default_value(s->asm_.regression.lambda), "regression: ridge penalty")
      ("dlib-cascade-depth", po::value(&s->dlib.cascade_depth)->default_value(s->dlib.cascade_depth), "cascade levels")
      ("dlib-trees", po::value(&s->dlib.trees_per_level)->default_value(s->dlib.trees_per_level), "regression trees per cascade level")
      ("dlib-oversampling", po::value(&s->dlib.oversampling)->default_value(s->dlib.oversampling), "initial shapes per training sample")
      ("dlib-boxes", po::value(&s->dlib.boxes_per_image)->default_value(s->dlib.boxes_per_image), "boxes per image: the landmarks' box and jittered copies")
      ("dlib-box-jitter", po::value(&s->dlib.box_jitter)->default_value(s->dlib.box_jitter), "largest shift and scale change of a jittered box, share of its side")
      ("dlib-tree-depth", po::value(&s->dlib.tree_depth)->default_value(s->dlib.tree_depth), "splits from a regression tree's root to a leaf")
      ("dlib-feature-pool", po::value(&s->dlib.feature_pool_size)->default_value(s->dlib.feature_pool_size), "candidate pixels per cascade level")
      ("dlib-nu", po::value(&s->dlib.nu)->default_value(s->dlib.nu), "shrinkage of each tree's step, in (0, 1]")
      ("augment", po::value(&s->augment)->default_value(s->augment), "none; mirror (every image also mirrored, points relabelled); dlib: asymmetric (mirrors and one-sided 3-D deformations)")
      ("augment-count", po::value(&s->augmentation.deformations)->default_value(s->augmentation.deformations), "asymmetric: one-sided deformations per image")
      ("augment-seed", po::value(&s->augmentation.seed)->default_value(s->augmentation.seed), "asymmetric: seed of the deformations' draws")
      ("augment-shapes", po::value<std::vector<std::string>>(&s->augment_shapes)->multitoken()->composing(), shapes_help.c_str())
      ("augment-max-shapes", po::value(&s->augmentation.max_shapes)->default_value(s->augmentation.max_shapes), "asymmetric: a deformation combines 1..N shapes of one side")
      ("augment-min-weight", po::value(&s->augmentation.min_weight)->default_value(s->augmentation.min_weight), "asymmetric: least weight of a shape (1: its full extent)")
      ("augment-max-weight", po::value(&s->augmentation.max_weight)->default_value(s->augmentation.max_weight), "asymmetric: greatest weight of a shape (at most 3; above 1 extrapolates the blendshape)")
      ("face3d", po::value(&s->face3d), "asymmetric: a face3d folder (ICT-FaceKit, ../shared/data/face3d) for its 57 blendshapes; the defaults need it");
  return options;
}

void PrintTrainHelp(const po::options_description& options) {
  std::cout << "usage: hemiface train --tracker aam|asm|dlib --images DIR --out MODEL\n\n"
               "Trains a model on every image in DIR that has a .pts file beside it (iBUG 68 points).\n"
               "Images without one are skipped and counted. aam, asm: the face detector's box relation to\n"
               "the landmarks is measured on the same images, so tracking starts where the detector puts faces.\n"
               "dlib: a shape predictor (dlib's trainer, dlib's file format) for --tracker dlib --model MODEL,\n"
               "trained from the dlib tracker's own boxes; about 10 s for 20 images with the defaults.\n"
               "--augment asymmetric --face3d DIR adds every image's mirror and --augment-count one-sided\n"
               "deformations of it (the 3-D face model's blendshapes, none of the phantoms' own), so that the\n"
               "model sees asymmetric faces (docs/asymmetric_model.md).\n"
            << options << "\n";
}

// Checks the options against each other and their bounds, and the folders and the model file;
// completes *s (the augmentation's shapes, ASM's shape model options as AAM's).
void CheckSettings(const po::variables_map& vm, Settings* s) {
  if (s->tracker.empty()) throw Error(ErrorKind::kUsage, "missing --tracker (aam, asm or dlib)");
  if (s->tracker != "aam" && s->tracker != "asm" && s->tracker != "dlib")
    throw Error(ErrorKind::kUsage, "cannot train tracker '" + s->tracker + "'; trainable: aam, asm, dlib");
  CheckTrackerOptions(vm, s->tracker);
  if (s->augment != "none" && s->augment != "mirror" && s->augment != "asymmetric")
    throw Error(ErrorKind::kUsage, "unknown --augment '" + s->augment + "'; known: none, mirror, asymmetric");
  if (s->augment == "asymmetric" && s->tracker != "dlib")
    throw Error(ErrorKind::kUsage, "--augment asymmetric applies to tracker 'dlib', not '" + s->tracker + "' (mirror applies to all)");
  for (const char* name : {"asm-stages", "asm-box-samples", "asm-near-samples", "asm-lambda"})
    if (vm.count(name) && !vm[name].defaulted() && s->asm_.fitter != "regression")
      throw Error(ErrorKind::kUsage, "--" + std::string(name) + " applies to --asm-fitter regression");
  for (const auto& [name, value] : vm)
    if (!value.defaulted() && (name.rfind("augment-", 0) == 0 || name == "face3d") && s->augment != "asymmetric")
      throw Error(ErrorKind::kUsage, "--" + name + " applies to --augment asymmetric");
  if (!s->augment_shapes.empty()) s->augmentation.shapes = SplitList(s->augment_shapes);
  s->asm_.shape = s->aam.shape;
  if (s->images.empty()) throw Error(ErrorKind::kUsage, "missing --images DIR (see 'hemiface train --help')");
  if (s->out.empty()) throw Error(ErrorKind::kUsage, "missing --out MODEL (see 'hemiface train --help')");
  std::string error;
  const bool valid = s->tracker == "aam" ? s->aam.Check(&error) : s->tracker == "asm" ? s->asm_.Check(&error) : s->dlib.Check(&error);
  if (!valid) throw Error(ErrorKind::kUsage, error);
  if (s->augment == "asymmetric" && !s->augmentation.Check(&error)) throw Error(ErrorKind::kUsage, error);
  if (!s->face3d.empty() && !fs::is_directory(s->face3d)) throw Error(ErrorKind::kInput, "--face3d '" + s->face3d + "' is not a folder");
  if (!fs::is_directory(s->images)) throw Error(ErrorKind::kInput, "--images '" + s->images + "' is not a folder");
  if (fs::exists(s->out) && !s->overwrite)
    throw Error(ErrorKind::kOutput, "model '" + s->out + "' already exists; pass --overwrite to replace it");
}

// The annotated images of --images and their landmarks (at least 2); returns how many images
// had no .pts.
int ReadTrainingImages(const Settings& s, const LandmarkScheme& scheme, std::vector<cv::Mat>* images, std::vector<Points>* shapes) {
  int without_pts = 0;
  for (const AnnotatedImage& annotated : ListAnnotatedImages(s.images, &without_pts)) {
    cv::Mat image = ReadImageFile(annotated.image);
    if (image.empty()) throw Error(ErrorKind::kInput, "cannot read image '" + annotated.image + "'");
    shapes->push_back(ReadPts(annotated.pts, scheme.num_points));
    images->push_back(std::move(image));
  }
  if (images->size() < 2)
    throw Error(ErrorKind::kData, "--images '" + s.images + "' has " + std::to_string(images->size()) +
                                      " annotated images; a model needs at least 2 (NAME.jpg with NAME.pts)");
  return without_pts;
}

// Of the annotated images, those reviewed in `hemiface annotate`, and those corrected there.
struct ReviewCounts {
  int reviewed = 0, corrected = 0;
};

ReviewCounts CountReviews(const std::string& folder) {
  const std::map<std::string, ReviewRecord> reviews = ReadReviewRecords(folder);
  ReviewCounts counts;
  for (const AnnotatedImage& annotated : ListAnnotatedImages(folder)) {
    const auto found = reviews.find(fs::path(annotated.image).filename().string());
    if (found == reviews.end()) continue;
    ++counts.reviewed;
    if (found->second.moved_points > 0) ++counts.corrected;
  }
  return counts;
}

// Trains and writes the model of s.tracker; returns its part of the summary, and in *line what
// the summary line says of it. aam, asm: *relation is measured on the images.
nlohmann::json TrainModel(const std::vector<cv::Mat>& images, const std::vector<Points>& shapes, const LandmarkScheme& scheme,
                          const Settings& s, FaceBoxRelation* relation, std::string* line) {
  if (s.tracker == "dlib") return TrainDlib(images, shapes, s, line);
  FaceDetector detector{FaceDetectorOptions()};
  std::vector<std::optional<FaceBox>> detections;
  *relation = MeasureFaceBoxRelation(&detector, images, shapes, &detections);
  return s.tracker == "aam" ? TrainAam(images, shapes, scheme, *relation, s, line)
                            : TrainAsm(images, shapes, scheme, *relation, detections, s, line);
}

// The summary's account of --augment.
nlohmann::json AugmentationJson(const Settings& s, const AugmentationCounts& augmented, size_t training_images, double seconds) {
  return {{"mode", s.augment},
          {"mirrors", augmented.mirrors},
          {"deformations", augmented.deformations},
          {"unfitted_photos", augmented.unfitted_photos},
          {"deformations_outside_image", augmented.outside_image},
          {"training_images", training_images},
          {"seconds", seconds},
          {"shapes", s.augment == "asymmetric" ? nlohmann::json(s.augmentation.shapes) : nlohmann::json::array()},
          {"note", s.augment == "asymmetric"
                       ? "mirrors relabelled with the iBUG mirror pairs; deformations: the photo's own face rendered by the 3-D "
                         "phantom renderer at its own pose with 1..max_shapes one-sided blendshapes of one side at uniform weights, "
                         "landmarks = annotations + the render's landmark displacement"
                       : s.augment == "mirror" ? "mirrors relabelled with the iBUG mirror pairs" : "none"}};
}

nlohmann::json BoxRelationJson(const Settings& s, const FaceBoxRelation& relation) {
  return {{"faces", relation.faces}, {"dx", relation.dx}, {"dy", relation.dy}, {"side", relation.side},
          {"note", s.tracker == "dlib"       ? "the dlib tracker's fixed 300-W relation (it uses no other)"
                   : relation.faces == 0 ? "no training image had a detected face: dlib's 300-W relation used"
                                         : "measured on the training images"}};
}

}  // namespace

int RunTrain(const std::vector<std::string>& args) {
  Settings s;
  const po::options_description options = TrainOptions(&s);
  po::variables_map vm;
  ParseStrict("train", args, options, po::positional_options_description(), &vm);
  if (vm.count("help")) {
    PrintTrainHelp(options);
    return 0;
  }
  CheckSettings(vm, &s);

  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  std::vector<cv::Mat> images;
  std::vector<Points> shapes;
  const int without_pts = ReadTrainingImages(s, scheme, &images, &shapes);
  const ReviewCounts reviews = CountReviews(s.images);

  const auto start = std::chrono::steady_clock::now();
  const size_t annotated_images = images.size();
  const AugmentationCounts augmented = Augment(s, scheme, &images, &shapes);
  const double augment_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  FaceBoxRelation relation;
  std::string line;
  nlohmann::json model = TrainModel(images, shapes, scheme, s, &relation, &line);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  model["path"] = s.out;
  model["sha256"] = Sha256OfFile(s.out);
  model["scheme"] = scheme.name;
  const nlohmann::json summary = {
      {"hemiface_version", kVersion},
      {"command", "train"},
      {"created", NowIso8601()},
      {"tracker", s.tracker},
      {"images", {{"folder", s.images},
                  {"annotated", annotated_images},
                  {"without_pts", without_pts},
                  {"reviewed", reviews.reviewed},
                  {"corrected", reviews.corrected},
                  {"review_note", "from annotations.json: images saved in 'hemiface annotate', and those with points moved "
                                  "from the original"}}},
      {"options", OptionsToJson(options, vm)},
      {"augmentation", AugmentationJson(s, augmented, images.size(), augment_seconds)},
      {"model", model},
      {"box_relation", BoxRelationJson(s, relation)},
      {"seconds", seconds}};
  WriteJsonFile(summary, s.out + ".json");
  std::cout << "trained " << s.tracker << " on " << annotated_images << " images (" << without_pts << " without .pts skipped) in "
            << seconds << " s: " << line;
  if (s.augment != "none")
    std::cout << "\naugmented (" << s.augment << "): " << augmented.mirrors << " mirrors, " << augmented.deformations
              << " one-sided deformations (" << augmented.unfitted_photos << " photos not fitted, " << augmented.outside_image
              << " deformations with a point outside the image dropped), " << images.size() << " training images";
  std::cout << "\nreviewed in 'hemiface annotate': " << reviews.reviewed << " of " << annotated_images
            << " images, " << reviews.corrected << " corrected (points moved)\nmodel: " << s.out << "\nsummary: " << s.out << ".json\n";
  return 0;
}

}  // namespace hemiface::cli
