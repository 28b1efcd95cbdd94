// framework/phantom/phantom_2d.h: the displacement model, the injected asymmetry and the warp.

#include "framework/phantom/phantom_2d.h"

#include <doctest/doctest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "framework/geometry/procrustes.h"
#include "framework/util/errors.h"
#include "tests/support/test_support.h"

using namespace hemiface;

namespace {

// A mirror-symmetric real face about the vertical line x = 256, in image coordinates.
Points SymmetricFaceInImage() {
  Points p = testing::SymmetricFace68();
  p.col(0).array() += 256;
  return p;
}

Points Rotated(const Points& p, double radians, const Eigen::RowVector2d& centre) {
  Eigen::Matrix2d r;
  r << std::cos(radians), -std::sin(radians), std::sin(radians), std::cos(radians);
  return ((p.rowwise() - centre) * r.transpose()).rowwise() + centre;
}

std::set<int> MovedPoints(const Points& displacement) {
  std::set<int> moved;
  for (int i = 0; i < displacement.rows(); ++i)
    if (displacement.row(i).norm() > 0) moved.insert(i);
  return moved;
}

double Iod(const Points& p) { return (p.row(45) - p.row(36)).norm(); }


}  // namespace

TEST_CASE("symmetric expressions inject zero asymmetry") {
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  const Points face = SymmetricFaceInImage();
  for (PhantomExpression e : {PhantomExpression::kSmile, PhantomExpression::kBrow, PhantomExpression::kEyeClose}) {
    CAPTURE(ToString(e));
    const Points d = PhantomDisplacement(face, e, 0.7, 0.7);
    CHECK(d.norm() > 1);
    CHECK(InjectedAsymmetry(scheme, face, d) < 1e-12);
    // Tilted by 25 degrees the face's own axes carry the expression: still symmetric.
    const Points tilted = Rotated(face, 0.436, Eigen::RowVector2d(256, 250));
    CHECK(InjectedAsymmetry(scheme, tilted, PhantomDisplacement(tilted, e, 0.7, 0.7)) < 1e-12);
  }
  CHECK(PhantomDisplacement(face, PhantomExpression::kNeutral, 1, 1).isZero());
  CHECK(PhantomDisplacement(face, PhantomExpression::kPan, 1, 1).isZero());
}

TEST_CASE("a left smile moves only the subject's left mouth points: outward (image right) and up") {
  const Points face = testing::RealFace68();
  const double iod = Iod(face);
  const Points d = PhantomDisplacement(face, PhantomExpression::kSmile, 1.0, 0.0);
  CHECK(MovedPoints(d) == std::set<int>{12, 13, 52, 53, 54, 55, 56, 63, 64, 65});
  // The face's axes: `across` from the subject's right outer eye corner to the left one.
  const Eigen::RowVector2d across = (face.row(45) - face.row(36)) / iod, up(across.y(), -across.x());
  CHECK(up.y() < -0.99);  // the photo's face is nearly upright, so up is nearly -y
  for (int corner : {54, 64}) {
    CHECK(d.row(corner).dot(across) == doctest::Approx(0.16 * iod));
    CHECK(d.row(corner).dot(up) == doctest::Approx(0.10 * iod));
    CHECK(d(corner, 0) > 0.15 * iod);   // image right
    CHECK(d(corner, 1) < -0.09 * iod);  // image up
  }
  // The upper lip next to the corner: half as far out, nine tenths as far up.
  CHECK(d.row(53).dot(across) == doctest::Approx(0.5 * 0.16 * iod));
  CHECK(d.row(53).dot(up) == doctest::Approx(0.9 * 0.10 * iod));
  const Points right = PhantomDisplacement(face, PhantomExpression::kSmile, 0.0, 1.0);
  CHECK(MovedPoints(right) == std::set<int>{3, 4, 48, 49, 50, 58, 59, 60, 61, 67});
  CHECK(right(48, 0) < 0);
  CHECK(right(48, 1) < 0);
  // Hand-computed: each moved point's partner stays, so each of the 10 pairs contributes
  // |d| / 2, among 29 pairs + 10 midline points; |d| = hypot(out * 0.16, up * 0.10) IOD.
  const double fractions[10][2] = {{1, 1}, {1, 1}, {0.5, 0.9}, {0.5, 0.9}, {0.2, 0.7},
                                   {0.5, 0.5}, {0.5, 0.9}, {0.3, 0.4}, {0.2, 0.3}, {0.15, 0.25}};
  double sum_squares = 0;
  for (const auto& f : fractions) sum_squares += std::pow(std::hypot(f[0] * 0.16, f[1] * 0.10) / 2, 2);
  const double expected = std::sqrt(sum_squares / 39);
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  CHECK(InjectedAsymmetry(scheme, face, d) == doctest::Approx(expected).epsilon(1e-9));
  // On a symmetric face the right smile is the left one's mirror image: same asymmetry.
  const Points sym = SymmetricFaceInImage();
  CHECK(InjectedAsymmetry(scheme, sym, PhantomDisplacement(sym, PhantomExpression::kSmile, 0, 0.6)) ==
        doctest::Approx(InjectedAsymmetry(scheme, sym, PhantomDisplacement(sym, PhantomExpression::kSmile, 0.6, 0))));
  // Linear in the amount.
  CHECK(InjectedAsymmetry(scheme, face, PhantomDisplacement(face, PhantomExpression::kSmile, 0.5, 0)) ==
        doctest::Approx(0.5 * expected));
}

TEST_CASE("brow raise and eye closure move only their side's points, by the model's amounts") {
  const Points face = testing::RealFace68();
  const double iod = Iod(face);
  const Points brow = PhantomDisplacement(face, PhantomExpression::kBrow, 1.0, 0.0);
  CHECK(MovedPoints(brow) == std::set<int>{22, 23, 24, 25, 26});
  CHECK(brow.row(24).norm() == doctest::Approx(0.08 * iod));
  CHECK(brow(24, 1) < -0.079 * iod);  // up
  const Points eye = PhantomDisplacement(face, PhantomExpression::kEyeClose, 0.0, 1.0);
  CHECK(MovedPoints(eye) == std::set<int>{37, 38});
  CHECK((face.row(37) + eye.row(37)).isApprox(face.row(37) + 0.9 * (face.row(41) - face.row(37))));
  CHECK((face.row(38) + eye.row(38)).isApprox(face.row(38) + 0.9 * (face.row(40) - face.row(38))));
  CHECK(MovedPoints(PhantomDisplacement(face, PhantomExpression::kEyeClose, 0.5, 0.0)) == std::set<int>{43, 44});
  PhantomModel model;
  model.brow_up = 0.2;
  CHECK(PhantomDisplacement(face, PhantomExpression::kBrow, 0.0, 1.0, model).row(19).norm() == doctest::Approx(0.2 * iod));
}

TEST_CASE("injected asymmetry: rotation of the whole face changes nothing; pan is not asymmetry") {
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  const Points face = testing::RealFace68();
  const Points tilted = Rotated(face, -0.3, Eigen::RowVector2d(260, 250));
  for (PhantomExpression e : {PhantomExpression::kSmile, PhantomExpression::kBrow, PhantomExpression::kEyeClose}) {
    CAPTURE(ToString(e));
    const double upright = InjectedAsymmetry(scheme, face, PhantomDisplacement(face, e, 0.9, 0.2));
    CHECK(upright > 0.001);
    CHECK(InjectedAsymmetry(scheme, tilted, PhantomDisplacement(tilted, e, 0.9, 0.2)) == doctest::Approx(upright).epsilon(1e-9));
  }
  const PhantomRenderer renderer(cv::Mat(600, 512, CV_8UC3, cv::Scalar::all(90)), face);
  PhantomState pan;
  pan.expression = PhantomExpression::kPan;
  pan.pan = Eigen::Vector2d(40, -7);
  CHECK(renderer.InjectedAsymmetry(pan) == 0);
  CHECK((renderer.Landmarks(pan).rowwise() - pan.pan.transpose()).isApprox(renderer.neutral()));
}

TEST_CASE("the symmetrised shape is exactly mirror-symmetric and close to the original") {
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  const Points face = testing::RealFace68();
  const Points symmetric = SymmetrisedShape(scheme, face);
  // The Procrustes asymmetry's alignment: reflected right side onto the left side, det R = +1.
  Points left(39, 2), right(39, 2);
  int k = 0;
  for (const MirrorPair& p : scheme.pairs) left.row(k) = symmetric.row(p.left), right.row(k++) = symmetric.row(p.right);
  for (int m : scheme.midline) left.row(k) = symmetric.row(m), right.row(k++) = symmetric.row(m);
  CHECK(AlignProcrustes(ReflectX(right), left).rms < 1e-9);
  const double moved = std::sqrt((symmetric - face).rowwise().squaredNorm().mean());
  CHECK(moved > 0.5);  // the photo's face is not symmetric
  CHECK(moved < 0.05 * Iod(face));
  CHECK(SymmetrisedShape(scheme, SymmetricFaceInImage()).isApprox(SymmetricFaceInImage(), 1e-12));
  const PhantomRenderer renderer(cv::Mat(600, 512, CV_8UC3), face);
  CHECK(renderer.neutral().isApprox(symmetric));
  PhantomRendererOptions keep;
  keep.symmetrise = false;
  CHECK(PhantomRenderer(cv::Mat(600, 512, CV_8UC3), face, keep).neutral() == face);
}

TEST_CASE("rendering: the unchanged neutral face reproduces the photo; a pan shifts it over grey") {
  const cv::Mat photo = cv::imread(testing::GraceHopperPhoto());
  REQUIRE(!photo.empty());
  PhantomRendererOptions keep;
  keep.symmetrise = false;
  const PhantomRenderer renderer(photo, testing::RealFace68(), keep);
  const cv::Mat neutral = renderer.Render(PhantomState());
  REQUIRE(neutral.size() == photo.size());
  REQUIRE(neutral.type() == photo.type());
  std::vector<cv::Point> points, hull;
  for (int i = 0; i < 68; ++i)
    points.emplace_back(static_cast<int>(testing::RealFace68()(i, 0)), static_cast<int>(testing::RealFace68()(i, 1)));
  cv::convexHull(points, hull);
  cv::Mat face_area(photo.size(), CV_8U, cv::Scalar(0));
  cv::fillConvexPoly(face_area, hull, cv::Scalar(255));
  cv::Mat difference;
  cv::absdiff(neutral, photo, difference);
  std::vector<cv::Mat> channels;
  cv::split(difference, channels);
  double worst_face = 0;
  for (const cv::Mat& c : channels) {
    double m = 0;
    cv::minMaxLoc(c, nullptr, &m, nullptr, nullptr, face_area);
    worst_face = std::max(worst_face, m);
  }
  MESSAGE("neutral render vs photo inside the face: max difference " << worst_face << ", mean " << cv::mean(difference, face_area));
  CHECK(worst_face <= 1);  // bilinear sampling at pixel centres, up to float rounding
  CHECK(cv::mean(difference)[0] < 0.1);

  PhantomState pan;
  pan.expression = PhantomExpression::kPan;
  pan.pan = Eigen::Vector2d(20, 0);
  const cv::Mat shifted = renderer.Render(pan);
  cv::Mat patch_difference;
  cv::absdiff(shifted(cv::Rect(220, 150, 100, 150)), photo(cv::Rect(200, 150, 100, 150)), patch_difference);
  double worst_patch = 0;
  cv::minMaxLoc(patch_difference.reshape(1), nullptr, &worst_patch);
  CHECK(worst_patch <= 1);
  CHECK(shifted.at<cv::Vec3b>(300, 5) == cv::Vec3b(128, 128, 128));  // uncovered on the left
}

TEST_CASE("rendering a closed mouth (inner lips on each other, as 300-W annotates it) covers the whole frame") {
  // The face scaled into a 320 x 320 image, as the faces68 photos are; symmetrised (default),
  // every frame pixel must come from the photo, none left grey. Before the triangulation
  // handled coincident points, a third of such a frame was grey or folded.
  const Points face = testing::ClosedMouthFace68();
  const PhantomRenderer renderer(cv::Mat(320, 320, CV_8UC3, cv::Scalar(10, 200, 30)), face);
  PhantomState smile;
  smile.expression = PhantomExpression::kSmile;
  smile.amount_left = 1;
  for (const PhantomState& state : {PhantomState(), smile}) {
    const cv::Mat frame = renderer.Render(state);
    cv::Mat grey;
    cv::inRange(frame, cv::Scalar(128, 128, 128), cv::Scalar(128, 128, 128), grey);
    CHECK(cv::countNonZero(grey) == 0);
  }
}

TEST_CASE("rendering: a left smile changes the subject's left mouth corner, not the far side of the face") {
  const cv::Mat photo = cv::imread(testing::GraceHopperPhoto());
  REQUIRE(!photo.empty());
  const PhantomRenderer renderer(photo, testing::RealFace68());
  PhantomState smile;
  smile.expression = PhantomExpression::kSmile;
  smile.side = PhantomSide::kLeft;
  smile.amount_left = 1;
  const cv::Mat neutral = renderer.Render(PhantomState()), smiling = renderer.Render(smile);
  cv::Mat difference;
  cv::absdiff(neutral, smiling, difference);
  cv::cvtColor(difference, difference, cv::COLOR_BGR2GRAY);
  // Left corner 54 sits near (301, 277); the right corner 48 near (232, 281).
  CHECK(cv::countNonZero(difference(cv::Rect(290, 260, 30, 30)) > 10) > 50);
  CHECK(cv::countNonZero(difference(cv::Rect(215, 265, 30, 30)) > 2) == 0);
  CHECK(cv::countNonZero(difference(cv::Rect(0, 0, 512, 140)) > 2) == 0);  // above the brows
}

TEST_CASE("amounts that turn the warp over are refused with the frame named") {
  PhantomRenderer renderer(cv::Mat(600, 512, CV_8UC3, cv::Scalar::all(0)), testing::RealFace68());
  PhantomState state;
  state.frame = 17;
  state.expression = PhantomExpression::kSmile;
  state.amount_left = 1;
  CHECK_NOTHROW(renderer.CheckUnfolded(state));
  state.amount_left = 5;
  CHECK_THROWS_WITH_AS(renderer.Render(state), doctest::Contains("phantom frame 17: the smile turns the warp's triangle"), Error);
  for (PhantomExpression e : {PhantomExpression::kBrow, PhantomExpression::kEyeClose}) {
    state.expression = e;
    state.amount_left = state.amount_right = 1;
    CHECK_NOTHROW(renderer.CheckUnfolded(state));
  }
}

TEST_CASE("the renderer refuses landmarks it cannot use") {
  const cv::Mat image(600, 512, CV_8UC3);
  CHECK_THROWS_WITH_AS(PhantomRenderer(image, Points::Zero(5, 2)), "phantom: the photo's landmarks have 5 points, not 68", Error);
  Points same_corners = testing::RealFace68();
  same_corners.row(45) = same_corners.row(36);
  CHECK_THROWS_WITH_AS(PhantomRenderer(image, same_corners),
                       "phantom: the photo's outer eye corners (points 36 and 45) are less than 1 px apart", Error);
  Points nan_point = testing::RealFace68();
  nan_point(3, 1) = NAN;
  CHECK_THROWS_WITH_AS(PhantomRenderer(image, nan_point), "phantom: the photo's landmarks hold a non-finite value", Error);
}
