#pragma once
// Peer baseline for the AAM benchmark: OpenCV contrib's cv::face::FacemarkAAM (the GSoC 2017
// Facemark AAM, a project-out inverse compositional fitter on grey levels) trained on the same
// images and landmarks as ours and started from the same face boxes, so that the benchmark
// compares fitters rather than training sets or initialisations.
//
// FacemarkAAM has no notion of a face box: fitConfig() takes, per face, a similarity (R, t,
// scale) that places its mean shape s0 in the image (shape = scale * R * s0 + t) and ignores
// the box itself. Two ways to get that similarity from a box are offered:
//   - box relation (default): the mean shape is put where the landmarks sit relative to such
//     a box (centre offset and side in units of the landmarks' RMS size), upright;
//   - eye cascade: what OpenCV's samples/facemark_demo_aam.cpp does in getInitialFitting(),
//     a Haar eye detector inside the box, and R, scale and t from the two eye centres against
//     the mean shape's (36+39)/2 and (42+45)/2; faces where it does not find exactly two eyes
//     at a scale within 2x of the box's (the sample skips them) fall back to the box relation.
// The eye cascade gives FacemarkAAM a second detector our AAM does not have, so the box
// relation is the like-for-like comparison; the eye cascade shows what OpenCV's own recipe gets.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "framework/geometry/landmarks.h"

namespace hemiface::bench {

using hemiface::Points;  // N x 2, 0-based pixel coordinates

// Where the landmarks sit relative to a face box, in units of the landmarks' RMS size
// (root mean square distance of the points from their centroid): box centre = centroid +
// (dx, dy) * size, box side (mean of width and height) = side * size. The defaults are the
// dlib HOG detector's on ../shared/data/faces68/train, as measured by
// bench/dlib_box_relation_bench (the constants of the dlib tracker's BoxRelation), for boxes
// passed as cv::Rect(left, top, width(), height()) of the dlib rectangle.
struct FacemarkAamBoxRelation {
  double dx = -0.008;
  double dy = -0.143;
  double side = 2.825;
};

struct FacemarkAamPeerOptions {
  // Texture models trained, one per entry: 1 samples the face at the mean shape's own size
  // (about the training faces' size), 2 at half that resolution, and so on. OpenCV's default
  // is {1}; its sample trains {1, 2, 4} and fits with the last (fastest, coarsest).
  std::vector<float> scales = {1.0f};
  // Which entry of `scales` fits; -1: the last one, as the sample does. FacemarkAAM itself
  // indexes past the end for an index >= scales.size(), so this is checked here.
  int fit_scale_index = 0;
  // Fit at each scale from the last down to fit_scale_index, each started from the
  // similarity of the previous result (Config carries no shape parameters, so each stage
  // restarts from the mean shape in the refined pose). Not something OpenCV does by itself.
  bool coarse_to_fine = false;

  // FacemarkAAM::Params; 0 keeps OpenCV's default (in brackets).
  int max_n = 0;   // shape PCA modes kept in training [136, i.e. all]
  int max_m = 0;   // texture PCA modes kept in training [550]
  int n = 0;       // shape modes used in fitting [10]
  int m = 0;       // texture modes used in fitting [200]
  int n_iter = 0;  // fitting iterations, always all of them: there is no convergence test [50]

  FacemarkAamBoxRelation box_relation;
  // Non-empty: initialise like the OpenCV sample with this Haar eye cascade (e.g.
  // /usr/share/opencv4/haarcascades/haarcascade_eye.xml from Debian's opencv-data).
  std::string eye_cascade_path;

  // Where FacemarkAAM writes its model file (facemark_aam.yaml, base64, tens of MB; the write
  // is inside training() and so in train_seconds). Empty: the model is not saved.
  std::string work_dir;
};

struct FacemarkAamPeerResult {
  std::vector<Points> fitted;  // one per test image (empty Points if fit failed)
  std::vector<bool> ok;
  double train_seconds = 0;
  double fit_seconds_per_face = 0;  // wall time of fitConfig() only, per face, excluding image loading
  std::string notes;                // params used, initialisations, failures, quirks
};

// Trains a FacemarkAAM on the training images (BGR CV_8UC3) and their 68 iBUG points, then
// fits every test image once from its box. A cv::Exception or a non-finite result on a test
// image marks it ok = false and the run goes on. Throws hemiface::Error(kUsage) for
// mismatched counts or bad options, Error(kData) for an empty or non-BGR image, a shape that
// is not 68 finite points, or a cv::Exception during training; Error(kModel) for an eye
// cascade that does not load.
FacemarkAamPeerResult RunFacemarkAamPeer(const std::vector<cv::Mat>& train_images,
                                         const std::vector<Points>& train_points,
                                         const std::vector<cv::Mat>& test_images,
                                         const std::vector<cv::Rect>& test_boxes,
                                         const FacemarkAamPeerOptions& options);

}  // namespace hemiface::bench
