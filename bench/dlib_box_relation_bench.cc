// hemiface_dlib_box_relation_bench [FACES_DIR]
//
// Where dlib's HOG detector puts its box relative to the landmarks it leads to, and whether
// starting the shape predictor from that relation beats the raw detection box. This is the
// measurement behind the constants of the dlib tracker's BoxRelation: on faces with exactly
// one detection, every 3rd image (0, 3, 6, ...) gives the relation (box centre offset and side
// in units of the landmarks' RMS size), and every 3rd image from 1 is scored by NME (mean
// point error / outer-eye-corner distance, against the .pts ground truth) for the raw box
// and for boxes refined through the measured relation. Default FACES_DIR:
// ../shared/data/faces68/train. Note dlib's model was trained on 300-W: its errors here are
// optimistic. Asserts nothing.

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "backends/dlib/flat_shape_predictor.h"
#include "framework/geometry/procrustes.h"
#include "framework/io/pts_io.h"
#include "framework/util/errors.h"

namespace {

using hemiface::Points;

struct Relation {
  double dx = 0, dy = 0, side = 0;
};

Relation Between(const dlib::rectangle& box, const Points& points) {
  const Eigen::Vector2d c = hemiface::Centroid(points);
  const double size = hemiface::RmsSize(points);
  return {(0.5 * (box.left() + box.right()) - c.x()) / size, (0.5 * (box.top() + box.bottom()) - c.y()) / size,
          0.5 * (box.width() + box.height()) / size};
}

// The box the dlib tracker would hand its predictor under relation `r`.
dlib::rectangle Apply(const Relation& r, const Points& points) {
  return hemiface::ToDlibRectangle(hemiface::FaceBoxRelation{r.dx, r.dy, r.side}.Apply(points));
}

double Nme(const Points& p, const Points& truth) {
  return (p - truth).rowwise().norm().mean() / (truth.row(36) - truth.row(45)).norm();
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "../shared/data/faces68/train";
  if (!std::filesystem::is_directory(dir)) {
    std::cerr << "hemiface_dlib_box_relation_bench: '" << dir << "' is not a folder (the faces68 data in ../shared/data)\n";
    return 3;
  }
  std::vector<std::string> images;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".jpg") images.push_back(e.path().string());
  std::sort(images.begin(), images.end());

  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  hemiface::FlatShapePredictor predictor;
  std::ifstream model("/usr/share/dlib/shape_predictor_68_face_landmarks.dat", std::ios::binary);
  predictor.Load(model);

  std::vector<Relation> relations;
  struct Scored {
    cv::Mat image;
    dlib::rectangle box;
    Points truth;
  };
  std::vector<Scored> scored;
  for (size_t i = 0; i < images.size(); ++i) {
    if (i % 3 == 2) continue;
    cv::Mat image = cv::imread(images[i]);
    const dlib::cv_image<dlib::bgr_pixel> view(image);
    const std::vector<dlib::rectangle> found = detector(view);
    if (found.size() != 1) continue;
    if (i % 3 == 0) {
      relations.push_back(Between(found[0], predictor.Predict(view, found[0])));
    } else {
      const std::string pts = images[i].substr(0, images[i].size() - 4) + ".pts";
      scored.push_back({image, found[0], hemiface::ReadPts(pts, 68)});
    }
  }
  Relation mean;
  for (const Relation& r : relations) {
    mean.dx += r.dx / static_cast<double>(relations.size());
    mean.dy += r.dy / static_cast<double>(relations.size());
    mean.side += r.side / static_cast<double>(relations.size());
  }
  Relation sd;
  for (const Relation& r : relations) {
    sd.dx += std::pow(r.dx - mean.dx, 2) / static_cast<double>(relations.size());
    sd.dy += std::pow(r.dy - mean.dy, 2) / static_cast<double>(relations.size());
    sd.side += std::pow(r.side - mean.side, 2) / static_cast<double>(relations.size());
  }
  double raw = 0, once = 0, settled = 0;
  for (const Scored& s : scored) {
    const dlib::cv_image<dlib::bgr_pixel> view(s.image);
    const Points p0 = predictor.Predict(view, s.box);
    Points p = predictor.Predict(view, Apply(mean, p0));
    once += Nme(p, s.truth) / static_cast<double>(scored.size());
    for (int pass = 0; pass < 5; ++pass) p = predictor.Predict(view, Apply(mean, p));
    raw += Nme(p0, s.truth) / static_cast<double>(scored.size());
    settled += Nme(p, s.truth) / static_cast<double>(scored.size());
  }
  std::cout << "dlib box relation benchmark (" << dir << ")\n"
            << "relation measured on " << relations.size() << " faces: dx " << mean.dx << " (sd " << std::sqrt(sd.dx)
            << "), dy " << mean.dy << " (sd " << std::sqrt(sd.dy) << "), side " << mean.side << " (sd " << std::sqrt(sd.side)
            << ") in landmark RMS sizes\n"
            << "NME on " << scored.size() << " other faces: raw detection box " << raw << ", refined once " << once
            << ", refined 6 times " << settled << "\n";
  return 0;
}
