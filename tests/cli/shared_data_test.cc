// Integration on the real data in ../shared/data; skipped loudly when it is absent.

#include <doctest/doctest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "backends/common/shape_model.h"
#include "framework/geometry/landmark_scheme.h"
#include "framework/io/pts_io.h"
#include "framework/pose/face_mesh_3d.h"
#include "framework/pose/face_model_3d.h"
#include "framework/training/asymmetric_augment.h"
#include "framework/util/csv.h"
#include "tests/support/test_support.h"

using hemiface::testing::RunHemiface;

namespace {

nlohmann::json Summary(const std::string& dir) { return hemiface::testing::ReadJsonFile(dir + "/summary.json"); }


}  // namespace

TEST_CASE("talking_face.mp4: all 4,800 frames through the dlib tracker") {
  const std::string video = hemiface::testing::SharedDataOrSkip("videos/talking_face.mp4");
  const std::string out = hemiface::testing::FreshDir("shared_talking_face");
  const auto r = RunHemiface("measure '" + video + "' --out '" + out + "' --quiet");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json s = Summary(out);
  MESSAGE("talking_face: " << s["frames"].dump() << ", " << s["fps"] << " fps, asymmetry "
                           << s["statistics"]["procrustes_asym"].dump());
  CHECK(s["frames"]["total"] == 4800);
  // A near-frontal talking face: the tracker keeps it nearly everywhere (a hand passes near 8 s).
  CHECK(s["frames"]["success"].get<int>() >= 4700);
  // In the image plane: the same range as the 300-W ground truth replayed below (median 0.10),
  // small head turns and talking make a 2-D face measurably asymmetric. Seen from the front
  // (the pose step) most of it goes (docs/pose.md: median 0.032 on 2026-12-16).
  const double median = s["statistics"]["procrustes_asym_image"]["median"].get<double>();
  CHECK(median > 0.02);
  CHECK(median < 0.15);
  const double frontal = s["statistics"]["procrustes_asym"]["median"].get<double>();
  CHECK(frontal < 0.6 * median);
  CHECK(s["pose"]["run_counts"]["fitted"].get<int>() >= 4700);
  CHECK(s["pose"]["run_counts"]["failed"].get<int>() <= 10);
  hemiface::CsvReader reader(out + "/frames.csv");
  std::vector<std::string> f;
  int rows = 0;
  while (reader.Next(&f)) ++rows;
  CHECK(rows == 4800);
}

TEST_CASE("talking_face.mp4: person-specific AAM, ASM and dlib models from 20 dlib-annotated keyframes (issues 4 and 5 acceptance)") {
  const std::string video = hemiface::testing::SharedDataOrSkip("videos/talking_face.mp4");
  const std::string dir = hemiface::testing::FreshDir("shared_talking_face_models");
  auto r = RunHemiface("select-frames '" + video + "' --count 20 --annotate dlib --out '" + dir + "/keys'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  // The trackers are compared in the image plane: the pose step is tested above.
  r = RunHemiface("measure '" + video + "' -q --pose-correction none --out '" + dir + "/dlib'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.output);
  // 200 frames spread over the video, none of them a keyframe, where dlib has landmarks.
  std::ifstream in(dir + "/keys/selection.json");
  const nlohmann::json keys = nlohmann::json::parse(in);
  std::vector<bool> keyframe(4800, false);
  for (const auto& f : keys["frames"]) keyframe[f["frame"].get<size_t>()] = true;
  const std::vector<hemiface::Points> dlib = hemiface::testing::ReadFrameLandmarks(dir + "/dlib/frames.csv");
  REQUIRE(dlib.size() == 4800);
  std::vector<size_t> candidates;
  for (size_t f = 0; f < 4800; ++f)
    if (!keyframe[f] && dlib[f].rows() == 68) candidates.push_back(f);

  for (const std::string tracker : {"aam", "asm", "dlib"}) {
    CAPTURE(tracker);
    const std::string model = dir + "/face." + tracker;
    const std::string out = dir + "/" + tracker + "_model";  // dir/dlib holds the pretrained model's results
    r = RunHemiface("train --tracker " + tracker + " --images '" + dir + "/keys' --out '" + model + "'");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    r = RunHemiface("measure '" + video + "' --tracker " + tracker + " --model '" + model +
                    "' --measure all --pose-correction none -q --out '" + out + "'");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    const nlohmann::json s = Summary(out);
    CHECK(s["frames"]["total"] == 4800);
    CHECK(s["frames"]["success"] == 4800);
    const std::vector<hemiface::Points> ours = hemiface::testing::ReadFrameLandmarks(out + "/frames.csv");
    REQUIRE(ours.size() == 4800);
    double sum = 0, worst = 0;
    int compared = 0;
    for (int k = 0; k < 200; ++k) {
      const size_t f = candidates[candidates.size() * static_cast<size_t>(k) / 200];
      REQUIRE(ours[f].rows() == 68);
      const double iod = (dlib[f].row(36) - dlib[f].row(45)).norm();
      const double nme = (ours[f] - dlib[f]).rowwise().norm().mean() / iod;
      sum += nme;
      worst = std::max(worst, nme);
      ++compared;
    }
    MESSAGE("talking_face " << tracker << ": " << s["frames"].dump() << ", " << s["fps"] << " fps; NME vs dlib on " << compared
                            << " frames not used for training: mean " << sum / compared << ", max " << worst);
    CHECK(sum / compared <= 0.05);
  }
}

TEST_CASE("faces68: ground-truth .pts replayed over the annotated photos as stills") {
  const std::string faces = hemiface::testing::SharedDataOrSkip("faces68/train");
  const std::string out = hemiface::testing::FreshDir("shared_faces68");
  const auto r = RunHemiface("measure '" + faces + "' --stills --tracker replay --landmarks '" + faces + "' --out '" + out +
                             "' --quiet");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json s = Summary(out);
  MESSAGE("faces68 ground-truth asymmetry: " << s["statistics"]["procrustes_asym"].dump());
  CHECK(s["frames"]["total"] == 1675);
  CHECK(s["frames"]["success"] == 1675);
  // Photos whose head is turned beyond the yaw limit (35 deg) have no value.
  MESSAGE("faces68 pose-corrected asymmetry: " << s["statistics"]["procrustes_asym"].dump() << "; pose step: " << s["pose"]["run_counts"].dump());
  CHECK(s["statistics"]["procrustes_asym"]["count"].get<int>() + s["pose"]["run_counts"]["excluded"].get<int>() +
            s["pose"]["run_counts"]["failed"].get<int>() == 1675);
  CHECK(s["statistics"]["procrustes_asym"]["count"] >= 1500);
  CHECK(s["statistics"]["procrustes_asym"]["median"].get<double>() < s["statistics"]["procrustes_asym_image"]["median"].get<double>());
}

TEST_CASE("faces68: a shape model from 300-W ground truth keeps 98% of the variance in a few modes") {
  const std::string faces = hemiface::testing::SharedDataOrSkip("faces68/train");
  std::vector<hemiface::Points> train, held_out;
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(faces))
    if (entry.path().extension() == ".pts") files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  for (size_t i = 0; i < files.size(); ++i) (i % 5 == 0 ? held_out : train).push_back(hemiface::ReadPts(files[i], 68));
  const hemiface::ShapeModel model = hemiface::ShapeModel::Train(train, hemiface::LandmarkScheme::IBug68());
  // Held-out faces rebuilt from the model: error per point over the inter-ocular distance.
  double error = 0;
  for (const hemiface::Points& face : held_out) {
    const double iod = (face.row(36) - face.row(45)).norm();
    error += (model.Constrain(face) - face).rowwise().norm().mean() / iod / static_cast<double>(held_out.size());
  }
  MESSAGE("faces68 shape model: " << train.size() << " training shapes, " << model.num_modes() << " modes keep "
                                  << model.variance_kept() << " of the variance; held-out (" << held_out.size()
                                  << ") rebuild error " << error << " of the inter-ocular distance");
  CHECK(model.variance_kept() >= 0.98);
  CHECK(model.num_modes() >= 5);
  CHECK(model.num_modes() <= 40);
  CHECK(error < 0.05);
}

TEST_CASE("face3d: each default augmentation shape moves its own side of a faces68 photo's landmarks most") {
  const std::string face3d = hemiface::testing::SharedDataOrSkip("face3d");
  const std::string faces = hemiface::testing::SharedDataOrSkip("faces68/train");
  hemiface::FaceMesh3d mesh = hemiface::BuiltinFaceMesh3d();
  hemiface::AddFace3dExpressions(face3d, &mesh);
  const std::string photo = faces + "/helen_107288942_1";  // near-frontal (bench/phantom_validation.sh)
  const cv::Mat image = cv::imread(photo + ".jpg", cv::IMREAD_COLOR);
  REQUIRE_FALSE(image.empty());
  const hemiface::Points landmarks = hemiface::ReadPts(photo + ".pts", 68);
  const hemiface::LandmarkScheme scheme = hemiface::LandmarkScheme::IBug68();
  for (const std::string& shape : hemiface::DefaultAsymmetricShapes()) {
    hemiface::AsymmetricAugmentOptions options;
    options.shapes = {shape};
    options.deformations = 1;
    options.min_weight = options.max_weight = 1;
    const std::vector<hemiface::AugmentedFace> faces3d =
        hemiface::OneSidedDeformations(image, landmarks, mesh, hemiface::BuiltinFaceModel3d(), options, 0);
    REQUIRE(faces3d.size() == 1);
    // Mean movement of the subject's left points (higher x in this unmirrored photo) and right ones.
    double left = 0, right = 0;
    for (const hemiface::MirrorPair& pair : scheme.pairs) {
      left += (faces3d[0].landmarks.row(pair.left) - landmarks.row(pair.left)).norm() / 29.0;
      right += (faces3d[0].landmarks.row(pair.right) - landmarks.row(pair.right)).norm() / 29.0;
    }
    const int side = hemiface::BlendshapeSide(shape);
    const double own = side > 0 ? left : right, other = side > 0 ? right : left;
    // mouthLeft and mouthRight move the whole mouth sideways, toward the subject's left (higher x) or right.
    const double mouth_dx = (faces3d[0].landmarks - landmarks).block(48, 0, 20, 1).mean();
    MESSAGE(shape << " at 1: own side's points move " << own << " px on average, the other side's " << other
                  << " px; the mouth moves by " << mouth_dx << " px in x");
    if (shape == "mouthLeft" || shape == "mouthRight")
      CHECK(mouth_dx * side > 2);
    else
      CHECK(own > 3 * other);
  }
}
