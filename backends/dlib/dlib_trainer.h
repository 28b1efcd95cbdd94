#pragma once
// A person-specific shape predictor trained with dlib's own trainer (ensemble of regression
// trees, Kazemi & Sullivan 2014) on a few annotated frames of one subject: the report's
// per-subject protocol (an AAM on ~20 hand-annotated frames) with dlib's method. The model
// is written in dlib's shape_predictor format, so `--tracker dlib --model FILE` tracks with
// it, and dlib itself (C++ or Python) reads it. No dlib type appears here.
//
// Training samples: every image is used with the box the dlib tracker hands the predictor
// for its landmarks (`relation`), and with `boxes_per_image - 1` copies of that box shifted
// and scaled at random by up to `box_jitter` of its side, so the model tolerates the
// difference between a detection's box and a tracked one. dlib's trainer then starts every
// sample from `oversampling` initial shapes drawn from the other training shapes.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "backends/common/face_detector.h"
#include "framework/geometry/landmarks.h"

namespace hemiface {

struct DlibTrainingOptions {
  int cascade_depth = 10;        // cascade levels (dlib's default)
  // Regression trees per level. dlib's default is 500; on 20-21 frames of one face 100 trees
  // were as accurate (talking_face, 4,779 frames not trained on: mean NME against the
  // pretrained dlib 0.0132 with 100 trees, 0.0133 with 500) and train in 8 s instead of 45 s.
  int trees_per_level = 100;
  int tree_depth = 4;            // splits from root to leaf (dlib's default)
  int oversampling = 20;         // initial shapes per sample (dlib's default)
  int boxes_per_image = 10;      // the landmarks' box and jittered copies of it
  // Largest shift and scale change of a copy, share of the box side. The HOG detector's box
  // strays from the landmarks' box by sd 3-4% of its side in position and 8.5% in size
  // (FaceBoxRelation's sds), and a track starts from it: trained at 0.03, a model from 10
  // frames of the Grace Hopper phantom converged 28 px off the face from its first detection;
  // at 0.1 it is 0.4 px off (same accuracy on talking_face: NME 0.0134 against 0.0132).
  double box_jitter = 0.1;
  double nu = 0.1;               // shrinkage (dlib's default)
  int feature_pool_size = 400;   // candidate pixels per level (dlib's default)
  int threads = 2;               // training threads
  unsigned seed = 1;             // box jitter and dlib's trainer: the same inputs give the same model

  bool Check(std::string* error) const;
};

struct DlibTrainingSummary {
  int images = 0, samples = 0;
  // Mean landmark error (px) on the training images, each from its own box, predicted at
  // sub-pixel precision as the dlib tracker does and compared with the exact annotations.
  double training_error_px = 0;
};

// Trains on `images` (8-bit BGR) annotated with `shapes` (68 iBUG points each, image pixels)
// and writes the model to `path`. Throws Error(kUsage) for bad options, Error(kData) for
// shapes that are not 68 points inside their image, Error(kOutput) if `path` cannot be
// written.
DlibTrainingSummary TrainDlibShapePredictor(const std::vector<cv::Mat>& images, const std::vector<Points>& shapes,
                                            const FaceBoxRelation& relation, const DlibTrainingOptions& options,
                                            const std::string& path);

}  // namespace hemiface
