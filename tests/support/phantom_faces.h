#pragma once
// Faces with exactly known landmarks for the model trackers' tests: phantom frames of the
// packaged Grace Hopper photo (framework/phantom/phantom_2d.h).

#include <opencv2/core.hpp>
#include <vector>

#include "framework/geometry/landmarks.h"
#include "framework/phantom/phantom_script.h"

namespace hemiface::testing {

struct PhantomFaces {
  std::vector<cv::Mat> images;
  std::vector<Points> shapes;
};

PhantomState PhantomPose(PhantomExpression expression, PhantomSide side, double left, double right, double pan_x,
                         double pan_y);

// Renders each state (one renderer of the photo, built once).
PhantomFaces RenderPhantomFaces(const std::vector<PhantomState>& states);

// 12 faces: expressions on both sides and either side, and small head movements.
PhantomFaces PhantomTrainingFaces();

}  // namespace hemiface::testing
