#include "framework/phantom/synthetic_face_3d.h"

#include <cmath>

namespace hemiface {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::VectorXd FlatShape(const FaceModel3d& model, const SyntheticFace3d& face) {
  Eigen::VectorXd flat = model.mean;
  if (face.identity.size() > 0) flat += model.identity.leftCols(face.identity.size()) * face.identity;
  if (face.expression.size() > 0) flat += model.expression.leftCols(face.expression.size()) * face.expression;
  if (face.offset_mm.size() > 0) flat += face.offset_mm;
  return flat;
}

}  // namespace

Landmarks ProjectSyntheticFace3d(const FaceModel3d& model, const SyntheticFace3d& face, const Camera& camera,
                                 double noise_px, std::mt19937* rng) {
  const Eigen::VectorXd flat = FlatShape(model, face);
  const int n = model.num_points;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) centroid += flat.segment<3>(3 * i) / n;
  const Eigen::Matrix3d r = RayFromCamera(face.position_mm) * RotationXYZ(face.euler);
  const Eigen::Vector3d t = face.position_mm - r * centroid;
  auto to_camera = [&](const Eigen::Vector3d& p) { return Eigen::Vector3d(r * p + t); };
  Points points(n, 2);
  for (int i = 0; i < n; ++i) points.row(i) = camera.Project(to_camera(flat.segment<3>(3 * i))).transpose();
  const Eigen::Vector2d face_centre = camera.Project(face.position_mm);
  for (const ContourCircle& c : model.contour) {
    const Eigen::Vector3d p = flat.segment<3>(3 * c.point), centre = p + c.centre_offset;
    const Eigen::Vector3d u1 = c.outward, u2 = Eigen::Vector3d::UnitZ(), along = u2.cross(u1);
    // Outward in the image: perpendicular to the projected contour, away from the face.
    const Eigen::Vector2d tangent = camera.Project(to_camera(p + along)) - camera.Project(to_camera(p - along));
    Eigen::Vector2d outward(tangent.y(), -tangent.x());
    if (outward.dot(points.row(c.point).transpose() - face_centre) < 0) outward = -outward;
    double best = -1e300;
    for (int k = -900; k <= 900; ++k) {
      const double phi = k * 0.1 * kPi / 180.0;
      const Eigen::Vector2d q = camera.Project(to_camera(centre + c.radius * (std::cos(phi) * u1 + std::sin(phi) * u2)));
      if (q.dot(outward) > best) {
        best = q.dot(outward);
        points.row(c.point) = q.transpose();
      }
    }
  }
  if (noise_px > 0 && rng) {
    std::normal_distribution<double> noise(0.0, noise_px);
    for (int i = 0; i < n; ++i)
      for (int d = 0; d < 2; ++d) points(i, d) += noise(*rng);
  }
  return Landmarks::AllVisible(points);
}

Points FrontalSyntheticFace3d(const FaceModel3d& model, const SyntheticFace3d& face) {
  const Eigen::VectorXd flat = FlatShape(model, face);
  Points points(model.num_points, 2);
  for (int i = 0; i < model.num_points; ++i) points.row(i) = flat.segment<2>(3 * i).transpose();
  for (const ContourCircle& c : model.contour)
    points.row(c.point) = (flat.segment<3>(3 * c.point) + c.centre_offset + c.radius * c.outward).head<2>().transpose();
  return points;
}

Eigen::VectorXd SymmetrisingOffset(const FaceModel3d& model, const Eigen::VectorXd& identity,
                                   const std::vector<int>& mirror_partner) {
  SyntheticFace3d face;
  face.identity = identity;
  const Eigen::VectorXd flat = FlatShape(model, face);
  Eigen::VectorXd offset(flat.size());
  for (int i = 0; i < model.num_points; ++i) {
    const int j = mirror_partner[static_cast<size_t>(i)];
    Eigen::Vector3d mirrored = flat.segment<3>(3 * j);
    mirrored.x() = -mirrored.x();
    offset.segment<3>(3 * i) = 0.5 * (mirrored - flat.segment<3>(3 * i));
  }
  return offset;
}

}  // namespace hemiface
