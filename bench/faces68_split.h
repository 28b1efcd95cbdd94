#pragma once
// The split of ../shared/data/faces68/train that the generic-model benchmarks share
// (hemiface_generic_models_bench, hemiface_regression_search_bench): the images with a .pts
// beside them, sorted by name, every 5th (index % 5 == 4) held out for testing; and their
// score, NME.

#include <opencv2/core.hpp>

#include <climits>
#include <string>
#include <vector>

#include "framework/landmark_scheme.h"

namespace hemiface::bench {

struct Faces68Face {
  cv::Mat image;  // BGR
  Points shape;   // the 68 annotated points
  bool held_out = false;
};

// The faces of `dir` in name order, at most `max_train` training and `max_test` held-out
// ones (the first of each). Prints "SKIPPED: ..." and returns false if `dir` is absent.
bool LoadFaces68Split(const std::string& dir, std::vector<Faces68Face>* faces, int max_train = INT_MAX, int max_test = INT_MAX);

// Mean point-to-point error over the distance between the outer eye corners (iBUG 36, 45).
double Nme(const Points& p, const Points& truth);

}  // namespace hemiface::bench
