#pragma once
// The split of ../shared/data/faces68/train that the generic-model benchmarks share
// (hemiface_generic_models_bench, hemiface_regression_search_bench): the images with a .pts
// beside them, sorted by name, every 5th (index % 5 == 4) held out for testing; and their
// score, NME.

#include <opencv2/core.hpp>

#include <climits>
#include <string>
#include <vector>

#include "framework/geometry/landmark_scheme.h"

namespace hemiface::bench {

struct Faces68Face {
  cv::Mat image;  // BGR
  Points shape;   // the 68 annotated points
  bool held_out = false;
  std::string name;  // the file's stem
};

// The faces of `dir` in name order, at most `max_train` training and `max_test` held-out
// ones (the first of each). Prints "SKIPPED: ..." and returns false if `dir` is absent.
bool LoadFaces68Split(const std::string& dir, std::vector<Faces68Face>* faces, int max_train = INT_MAX, int max_test = INT_MAX);

// The split's training and held-out images and landmarks; with `mirror`, every training
// face's mirror (points relabelled) follows the training faces.
struct Faces68Sets {
  std::vector<cv::Mat> train_images, test_images;
  std::vector<Points> train_shapes, test_shapes;
  size_t photos = 0;  // training photos (without the mirrors)
};
Faces68Sets SplitSets(const std::vector<Faces68Face>& faces, bool mirror);

// Mean point-to-point error over the distance between the outer eye corners (iBUG 36, 45).
double Nme(const Points& p, const Points& truth);

}  // namespace hemiface::bench
