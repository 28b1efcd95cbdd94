#include "framework/pose/face_model_3d.h"

#include <cmath>
#include <sstream>

#include "framework/pose/face_mesh_3d.h"
#include "framework/util/errors.h"
#include "framework/util/text_lines.h"

namespace hemiface {

// The embedded framework/pose/data/face3d_ibug68.txt (generated at build time by cmake/embed_file.cmake).
extern const unsigned char kFace3dIbug68[];
extern const unsigned long kFace3dIbug68Size;

namespace {

constexpr double kMmPerCm = 10.0;

// ICT (x left, y up, z toward the viewer, cm) to the head frame (x left, y down, z into the head, mm).
Eigen::Vector3d HeadFromIct(double x, double y, double z) { return kMmPerCm * Eigen::Vector3d(x, -y, -z); }

[[noreturn]] void Fail(const std::string& name, int line, const std::string& what) {
  throw Error(ErrorKind::kModel, name + ":" + std::to_string(line) + ": " + what);
}

}  // namespace

Points3 FaceModel3d::Shape(const Eigen::VectorXd& identity_weights, const Eigen::VectorXd& expression_weights) const {
  Eigen::VectorXd flat = mean;
  if (identity_weights.size() > 0) flat += identity.leftCols(identity_weights.size()) * identity_weights;
  if (expression_weights.size() > 0) flat += expression.leftCols(expression_weights.size()) * expression_weights;
  Points3 points(num_points, 3);
  for (int i = 0; i < num_points; ++i) points.row(i) = flat.segment<3>(3 * i).transpose();
  return points;
}

std::vector<int> MirrorPartners(const FaceModel3d& model) {
  constexpr double kTolerance = 0.5;  // mm; the built-in file rounds to 0.1 mm
  const int n = model.num_points;
  std::vector<int> partner(static_cast<size_t>(n), -1);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d mirrored(-model.mean(3 * i), model.mean(3 * i + 1), model.mean(3 * i + 2));
    double best = kTolerance;
    for (int j = 0; j < n; ++j) {
      const double d = (model.mean.segment<3>(3 * j) - mirrored).norm();
      if (d <= best) {
        best = d;
        partner[static_cast<size_t>(i)] = j;
      }
    }
    if (partner[static_cast<size_t>(i)] < 0) return {};
  }
  for (int i = 0; i < n; ++i)
    if (partner[static_cast<size_t>(partner[static_cast<size_t>(i)])] != i) return {};
  return partner;
}

Eigen::MatrixXd SymmetricIdentityModes(const FaceModel3d& model) {
  const std::vector<int> partner = MirrorPartners(model);
  if (partner.empty()) return Eigen::MatrixXd();
  Eigen::MatrixXd modes = model.identity;
  for (Eigen::Index k = 0; k < modes.cols(); ++k) {
    for (int i = 0; i < model.num_points; ++i) {
      const int j = partner[static_cast<size_t>(i)];
      const Eigen::Vector3d mirrored(-model.identity(3 * j, k), model.identity(3 * j + 1, k), model.identity(3 * j + 2, k));
      modes.block<3, 1>(3 * i, k) = 0.5 * (model.identity.block<3, 1>(3 * i, k) + mirrored);
    }
  }
  return modes;
}

int FaceModel3d::ExpressionIndex(const std::string& wanted) const {
  for (size_t k = 0; k < expression_names.size(); ++k)
    if (expression_names[k] == wanted) return static_cast<int>(k);
  return -1;
}

FaceModel3d ReadFaceModel3d(std::istream& in, const std::string& name) {
  FaceModel3d model;
  std::string text;
  CommentedLineReader lines(in);
  if (!lines.Next(&text) || text != "hemiface-face3d 1")
    Fail(name, lines.line_number(), "not a hemiface 3-D face model (expected 'hemiface-face3d 1')");
  struct Contour {
    int point;
    double tx, ty, ox, oy, cx, cy, cz, radius;
  };
  std::vector<Contour> contours;
  std::vector<Eigen::VectorXd> identity, expression;
  bool have_neutral = false;
  while (lines.Next(&text)) {
    std::istringstream fields(text);
    std::string key;
    fields >> key;
    if (key == "rows") {
      if (!(fields >> model.num_points) || model.num_points < 1 || model.num_points > 10000)
        Fail(name, lines.line_number(), "bad row count");
    } else if (key == "contour") {
      Contour c{};
      if (!(fields >> c.point >> c.tx >> c.ty >> c.ox >> c.oy >> c.cx >> c.cy >> c.cz >> c.radius) ||
          c.point < 0 || c.point >= model.num_points || !(c.radius > 0 && c.radius < 1000))
        Fail(name, lines.line_number(), "bad contour line");
      contours.push_back(c);
    } else if (key == "shape") {
      std::string shape, kind;
      if (!(fields >> shape >> kind) || model.num_points < 1) Fail(name, lines.line_number(), "bad shape line (or no 'rows' before it)");
      Eigen::VectorXd values(3 * model.num_points);
      for (int i = 0; i < model.num_points; ++i) {
        if (!lines.Next(&text)) Fail(name, lines.line_number(), "shape '" + shape + "' ends after " + std::to_string(i) + " rows");
        std::istringstream xyz(text);
        double x, y, z;
        if (!(xyz >> x >> y >> z) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) ||
            std::abs(x) > 1000 || std::abs(y) > 1000 || std::abs(z) > 1000)
          Fail(name, lines.line_number(), "expected three coordinates");
        values.segment<3>(3 * i) = HeadFromIct(x, y, z);
      }
      if (kind == "neutral") {
        model.mean = values;
        have_neutral = true;
      } else if (kind == "identity") {
        identity.push_back(values);
        model.identity_names.push_back(shape);
      } else if (kind == "expression") {
        expression.push_back(values);
        model.expression_names.push_back(shape);
      } else {
        Fail(name, lines.line_number(), "unknown shape kind '" + kind + "'");
      }
    } else {
      Fail(name, lines.line_number(), "unknown line '" + key + "'");
    }
  }
  if (!have_neutral) Fail(name, lines.line_number(), "no neutral shape");
  auto stack = [&](const std::vector<Eigen::VectorXd>& columns) {
    Eigen::MatrixXd m(3 * model.num_points, static_cast<Eigen::Index>(columns.size()));
    for (size_t k = 0; k < columns.size(); ++k) m.col(static_cast<Eigen::Index>(k)) = columns[k];
    return m;
  };
  model.identity = stack(identity);
  model.expression = stack(expression);
  for (const Contour& c : contours) {
    ContourCircle circle;
    circle.point = c.point;
    circle.outward = Eigen::Vector3d(c.ox, -c.oy, 0).normalized();
    circle.centre_offset = HeadFromIct(c.cx, c.cy, c.cz) - model.mean.segment<3>(3 * c.point);
    circle.radius = kMmPerCm * c.radius;
    model.contour.push_back(circle);
  }
  return model;
}

const FaceModel3d& BuiltinFaceModel3d() {
  static const FaceModel3d model = [] {
    std::istringstream in(std::string(reinterpret_cast<const char*>(kFace3dIbug68), kFace3dIbug68Size));
    FaceModel3d m = ReadFaceModel3d(in, "face3d_ibug68.txt");
    m.name = "ict-facekit-ibug68";
    m.normalisation_a = 36;
    m.normalisation_b = 45;
    return m;
  }();
  return model;
}

const std::vector<ContourStrip>& BuiltinContourStrips() {
  static const std::vector<ContourStrip> strips = [] {
    std::vector<ContourStrip> result;
    const FaceModel3d& model = BuiltinFaceModel3d();
    const FaceMesh3d& mesh = BuiltinFaceMesh3d();
    for (const FaceMesh3d::Strip& strip : mesh.strips) {
      ContourStrip s;
      s.point = strip.point;
      for (const ContourCircle& c : model.contour)
        if (c.point == strip.point) s.outward = c.outward;
      const Eigen::RowVector3d origin = mesh.vertices_mm.row(mesh.landmark_vertex[static_cast<size_t>(strip.point)]);
      s.offsets_mm.resize(static_cast<Eigen::Index>(strip.vertices.size()), 3);
      for (size_t k = 0; k < strip.vertices.size(); ++k)
        s.offsets_mm.row(static_cast<Eigen::Index>(k)) = mesh.vertices_mm.row(strip.vertices[k]) - origin;
      result.push_back(s);
    }
    return result;
  }();
  return strips;
}

const FaceModel3d* FaceModelForScheme(const std::string& scheme_name) {
  if (scheme_name == "ibug68") return &BuiltinFaceModel3d();
  return nullptr;
}

}  // namespace hemiface
