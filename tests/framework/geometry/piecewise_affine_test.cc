#include "framework/geometry/piecewise_affine.h"

#include <doctest/doctest.h>

#include <opencv2/imgproc.hpp>

#include "tests/support/test_support.h"

using namespace hemiface;

TEST_CASE("Delaunay triangulation of a square and of a face") {
  Points square(4, 2);
  square << 0, 0, 10, 0, 10, 10, 0, 10;
  CHECK(DelaunayTriangles(square).size() == 2);
  const auto face = DelaunayTriangles(testing::RealFace68());
  CHECK(face.size() > 90);   // 68 points, most inside the hull: about 2n - hull - 2 triangles
  CHECK(face.size() < 130);
  for (const Triangle& t : face)
    for (int v : t) CHECK((v >= 0 && v < 68));
}

TEST_CASE("Delaunay triangulation with coincident points: the closed mouth of a 300-W annotation") {
  // A real face, its mouth closed as 300-W annotates it (inner lower lip 65-67 on the inner
  // upper lip 63-61), inside the corners and edge midpoints of a 320 x 320 image: the
  // triangles must tile the image exactly once. (They overlapped by a third of the image
  // while points were numbered by counting Subdiv2D's vertices, which skips a duplicate.)
  const Points face = testing::ClosedMouthFace68();
  Points all(76, 2);
  all << face, (Points(8, 2) << 0, 0, 159.5, 0, 319, 0, 319, 159.5, 319, 319, 159.5, 319, 0, 319, 0, 159.5).finished();
  const std::vector<Triangle> triangles = DelaunayTriangles(all);
  double area = 0;
  for (const Triangle& t : triangles) {
    for (int v : t) {
      CHECK((v >= 0 && v < 76));
      CHECK((v < 65 || v > 67));  // the later of each coincident pair is in no triangle
    }
    const Eigen::RowVector2d a = all.row(t[1]) - all.row(t[0]), b = all.row(t[2]) - all.row(t[0]);
    area += std::abs(a.x() * b.y() - a.y() * b.x()) / 2;
  }
  CHECK(area == doctest::Approx(319.0 * 319.0));
}

TEST_CASE("the warp with an affine source reproduces the affine image map exactly") {
  Points target(4, 2);
  target << 10, 10, 90, 10, 90, 70, 10, 70;
  const PiecewiseAffineWarp warp(target, DelaunayTriangles(target), cv::Size(100, 80));
  CHECK(cv::countNonZero(warp.mask()) > 80 * 60 - 200);
  // Source = target scaled by 2 and shifted: map(p) must be 2p + (5, 3) everywhere inside.
  Points source = (2.0 * target).rowwise() + Eigen::RowVector2d(5, 3);
  cv::Mat mx, my;
  warp.Maps(source, &mx, &my);
  double worst = 0;
  for (int y = 0; y < 80; ++y)
    for (int x = 0; x < 100; ++x)
      if (warp.mask().at<uchar>(y, x)) worst = std::max({worst, std::abs(mx.at<float>(y, x) - (2.0 * x + 5)),
                                                          std::abs(my.at<float>(y, x) - (2.0 * y + 3))});
  CHECK(worst < 1e-3);
  CHECK(mx.at<float>(0, 0) == -1.0f);
}

TEST_CASE("warping an image with identical source and target leaves it unchanged inside the mask") {
  cv::Mat image(80, 100, CV_8UC3);
  cv::randu(image, 0, 255);
  Points target(4, 2);
  target << 5, 5, 95, 5, 95, 75, 5, 75;
  const PiecewiseAffineWarp warp(target, DelaunayTriangles(target), image.size());
  const cv::Mat warped = warp.Warp(image, target, cv::INTER_NEAREST);
  cv::Mat difference;
  cv::absdiff(warped, image, difference);
  cv::Mat inside;
  cv::cvtColor(difference, inside, cv::COLOR_BGR2GRAY);
  inside.setTo(0, warp.mask() == 0);
  CHECK(cv::countNonZero(inside) == 0);
}
