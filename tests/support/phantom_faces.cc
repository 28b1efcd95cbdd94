#include "tests/support/phantom_faces.h"

#include <opencv2/imgcodecs.hpp>

#include "framework/phantom/phantom_2d.h"
#include "tests/support/test_support.h"

namespace hemiface::testing {

PhantomState PhantomPose(PhantomExpression expression, PhantomSide side, double left, double right, double pan_x,
                         double pan_y) {
  PhantomState state;
  state.expression = expression;
  state.side = side;
  state.amount_left = left;
  state.amount_right = right;
  state.pan = Eigen::Vector2d(pan_x, pan_y);
  return state;
}

PhantomFaces RenderPhantomFaces(const std::vector<PhantomState>& states) {
  static const PhantomRenderer renderer(cv::imread(GraceHopperPhoto(), cv::IMREAD_COLOR), RealFace68());
  PhantomFaces faces;
  for (const PhantomState& s : states) {
    faces.images.push_back(renderer.Render(s));
    faces.shapes.push_back(renderer.Landmarks(s));
  }
  return faces;
}

PhantomFaces PhantomTrainingFaces() {
  using E = PhantomExpression;
  using S = PhantomSide;
  auto p = PhantomPose;
  return RenderPhantomFaces({p(E::kNeutral, S::kBoth, 0, 0, 0, 0), p(E::kSmile, S::kBoth, 1, 1, 6, 0),
                             p(E::kSmile, S::kLeft, 1, 0, -6, 4), p(E::kSmile, S::kRight, 0, 1, 0, -5),
                             p(E::kBrow, S::kBoth, 1, 1, 3, 3), p(E::kBrow, S::kLeft, 1, 0, -3, 0),
                             p(E::kEyeClose, S::kBoth, 0.8, 0.8, 0, 6), p(E::kEyeClose, S::kRight, 0, 0.8, 5, -2),
                             p(E::kMouthPull, S::kLeft, 1, 0, -4, -4), p(E::kMouthPull, S::kRight, 0, 1, 4, 2),
                             p(E::kSmile, S::kBoth, 0.5, 0.5, -2, 2), p(E::kBrow, S::kRight, 0, 1, 2, -3)});
}

}  // namespace hemiface::testing
