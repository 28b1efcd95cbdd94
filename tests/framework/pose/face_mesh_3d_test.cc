// The shipped face mesh (framework/pose/data/face3d_mesh.txt) and the z-buffer rasteriser.

#include "framework/pose/face_mesh_3d.h"

#include <doctest/doctest.h>

#include <sstream>

#include "framework/phantom/mesh_renderer.h"
#include "framework/pose/face_model_3d.h"
#include "framework/pose/head_pose_fitter.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

TEST_CASE("the shipped mesh: counts, mirror partners, and the same face as the shipped landmark model") {
  const FaceMesh3d& mesh = BuiltinFaceMesh3d();
  REQUIRE(mesh.vertices_mm.rows() == 6706);
  CHECK(mesh.triangles.size() == 13120);
  REQUIRE(mesh.landmark_vertex.size() == 68);
  CHECK(mesh.strips.size() == 16);
  CHECK(mesh.borders.size() >= 3);  // the outline, the eyes, the mouth
  CHECK(mesh.borders[0].size() > 100);
  // Mirror partners: an involution, each the vertex's reflection to 0.1 mm.
  double worst_mirror = 0;
  bool involution = true;
  for (Eigen::Index v = 0; v < mesh.vertices_mm.rows(); ++v) {
    const int m = mesh.mirror[static_cast<size_t>(v)];
    involution = involution && mesh.mirror[static_cast<size_t>(m)] == v;
    Eigen::RowVector3d reflected = mesh.vertices_mm.row(m);
    reflected.x() = -reflected.x();
    worst_mirror = std::max(worst_mirror, (reflected - mesh.vertices_mm.row(v)).norm());
  }
  CHECK(involution);
  CHECK(worst_mirror < 0.15);
  // The landmark vertices are the landmark model's points, and the expressions move them alike.
  const FaceModel3d& model = BuiltinFaceModel3d();
  double worst_point = 0, worst_expression = 0;
  for (int i = 0; i < 68; ++i)
    worst_point = std::max(worst_point, (mesh.vertices_mm.row(mesh.landmark_vertex[static_cast<size_t>(i)]).transpose() -
                                         model.mean.segment<3>(3 * i)).norm());
  for (const std::string& name : DefaultPoseExpressions()) {
    const int j = mesh.ExpressionIndex(name), k = model.ExpressionIndex(name);
    REQUIRE(j >= 0);
    REQUIRE(k >= 0);
    Eigen::VectorXd weights = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(mesh.expressions.size()));
    weights(j) = 1;
    const Points3 moved = mesh.Shape(weights);
    for (int i = 0; i < 68; ++i) {
      const int v = mesh.landmark_vertex[static_cast<size_t>(i)];
      worst_expression = std::max(worst_expression, ((moved.row(v) - mesh.vertices_mm.row(v)).transpose() -
                                                     model.expression.col(k).segment<3>(3 * i)).norm());
    }
  }
  MESSAGE("mesh vs landmark model: points within " << worst_point << " mm, expressions within " << worst_expression << " mm");
  CHECK(worst_point < 0.1);
  CHECK(worst_expression < 0.1);
  // A mouth corner of mouthSmile_L moves: the subject's left (54), not the right (48).
  Eigen::VectorXd smile = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(mesh.expressions.size()));
  smile(mesh.ExpressionIndex("mouthSmile_L")) = 1;
  const Points3 smiling = mesh.Shape(smile);
  auto moved = [&](int point) {
    const int v = mesh.landmark_vertex[static_cast<size_t>(point)];
    return (smiling.row(v) - mesh.vertices_mm.row(v)).norm();
  };
  CHECK(moved(54) > 3);
  CHECK(moved(48) < 0.5);
}

TEST_CASE("a malformed mesh file is refused naming its line") {
  auto read = [](const std::string& text) {
    std::istringstream in(text);
    return ReadFaceMesh3d(in, "m.txt");
  };
  CHECK_THROWS_WITH_AS(read("something else\n"), doctest::Contains("m.txt:1: not a hemiface face mesh"), Error);
  CHECK_THROWS_WITH_AS(read("hemiface-face3d-mesh 1\nvertices 3\n0 0 0\n1 0 0\n"), doctest::Contains("m.txt:4: the file ends"), Error);
  CHECK_THROWS_WITH_AS(read("hemiface-face3d-mesh 1\nvertices 3\n0 0 0\n1 0 0\n0 1 0\nquads 1\n0 1 2 7\n"),
                       doctest::Contains("vertex 7 is not in the mesh"), Error);
  CHECK_THROWS_WITH_AS(read("hemiface-face3d-mesh 1\nwhat 3\n"), doctest::Contains("unknown line 'what'"), Error);
  FaceMesh3d mesh = BuiltinFaceMesh3d();
  CHECK_THROWS_AS(AddFace3dExpressions("/nonexistent/face3d", &mesh), Error);
}

// Two squares facing the camera, the nearer half over the farther.
TEST_CASE("the rasteriser: coverage, the nearer surface wins, back faces culled, perspective-correct depth") {
  const Camera camera = Camera::ForImage(200, 200);  // fx 156.25, centre (100, 100)
  Points3 points(8, 3);
  // Far square: x, y in [-100, 100] mm at z = 1000 (+-15.6 px); near: x in [0, 100] at z = 500.
  points << -100, -100, 1000, 100, -100, 1000, 100, 100, 1000, -100, 100, 1000,  //
      0, -50, 500, 100, -50, 500, 100, 50, 500, 0, 50, 500;
  // Counter-clockwise seen from the camera's side of the surface (x right, y down: clockwise
  // in the image's numbers is counter-clockwise as seen with y up).
  std::vector<std::array<int, 3>> triangles = {{0, 3, 2}, {0, 2, 1}, {4, 7, 6}, {4, 6, 5}};
  const MeshRaster r = RasteriseMesh(points, triangles, camera, cv::Size(200, 200));
  int far = 0, near = 0;
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 200; ++x) {
      const int t = r.triangle.at<int>(y, x);
      far += t == 0 || t == 1;
      near += t == 2 || t == 3;
    }
  // Far square: 31.25 px wide (about 32 x 32 pixel centres), less the part the near one hides.
  const double near_expected = (100 * 156.25 / 500) * (100 * 156.25 / 500);  // 31.25 x 31.25
  CHECK(near == doctest::Approx(near_expected).epsilon(0.08));
  CHECK(far == doctest::Approx(31.25 * 31.25 - 15.6 * 31.25).epsilon(0.1));
  CHECK(r.depth.at<float>(100, 110) == doctest::Approx(500));
  CHECK(r.depth.at<float>(100, 90) == doctest::Approx(1000));
  CHECK(std::isinf(r.depth.at<float>(5, 5)));
  CHECK(PointVisible(r, camera, Eigen::Vector3d(50, 0, 500)));
  CHECK_FALSE(PointVisible(r, camera, Eigen::Vector3d(50, 0, 1000)));  // behind the near square
  // The same squares wound the other way face away and are culled.
  for (auto& t : triangles) std::swap(t[1], t[2]);
  const MeshRaster culled = RasteriseMesh(points, triangles, camera, cv::Size(200, 200));
  CHECK(cv::countNonZero(culled.triangle >= 0) == 0);
  CHECK(cv::countNonZero(RasteriseMesh(points, triangles, camera, cv::Size(200, 200), false).triangle >= 0) > 900);
  // A slanted plane: depth at a pixel is the plane's along that pixel's ray (1/z interpolated).
  Points3 slanted(3, 3);
  slanted << -200, -200, 400, 200, -200, 1200, 0, 200, 800;
  const MeshRaster s = RasteriseMesh(slanted, {{0, 2, 1}}, camera, cv::Size(200, 200), false);
  const Eigen::Vector3d a = slanted.row(0), b = slanted.row(1), c = slanted.row(2);
  const Eigen::Vector3d normal = (b - a).cross(c - a);
  const Eigen::Vector3d ray((100 - camera.cx) / camera.fx, (100 - camera.cy) / camera.fy, 1);
  const double z = normal.dot(a) / normal.dot(ray);
  CHECK(s.depth.at<float>(100, 100) == doctest::Approx(z).epsilon(1e-4));
}

}  // namespace
}  // namespace hemiface
