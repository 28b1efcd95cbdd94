#include "framework/pose/face_mesh_3d.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "framework/util/errors.h"
#include "framework/util/text_lines.h"

namespace hemiface {

// The embedded framework/pose/data/face3d_mesh.txt (generated at build time by cmake/embed_file.cmake).
extern const unsigned char kFace3dMesh[];
extern const unsigned long kFace3dMeshSize;

namespace {

constexpr double kMmPerUnit = 0.1;  // the file's integer units
constexpr double kMmPerCm = 10.0;

// ICT's axes (x left, y up, z toward the viewer) to the head frame (x left, y down, z into the head).
Eigen::RowVector3d HeadFromIct(double x, double y, double z, double mm_per_unit) {
  return mm_per_unit * Eigen::RowVector3d(x, -y, -z);
}

[[noreturn]] void Fail(const std::string& name, int line, const std::string& what) {
  throw Error(ErrorKind::kModel, name + ":" + std::to_string(line) + ": " + what);
}

// The border: edges used by one triangle, chained into loops, the longest first.
std::vector<std::vector<int>> BorderLoops(const std::vector<std::array<int, 3>>& triangles) {
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) ++uses[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
  // Directed border edges as the triangles wind them, so each vertex has one successor.
  std::map<int, int> next;
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      if (uses[{std::min(a, b), std::max(a, b)}] == 1) next[a] = b;
    }
  std::vector<std::vector<int>> loops;
  std::map<int, bool> seen;
  for (const auto& [start, unused] : next) {
    if (seen[start]) continue;
    std::vector<int> loop;
    for (int v = start; !seen[v] && next.count(v); v = next[v]) {
      seen[v] = true;
      loop.push_back(v);
    }
    loops.push_back(loop);
  }
  std::stable_sort(loops.begin(), loops.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return loops;
}

}  // namespace

int FaceMesh3d::ExpressionIndex(const std::string& wanted) const {
  for (size_t k = 0; k < expressions.size(); ++k)
    if (expressions[k].name == wanted) return static_cast<int>(k);
  return -1;
}

Points3 FaceMesh3d::Shape(const Eigen::VectorXd& weights, const Points3& base) const {
  Points3 shape = base.rows() > 0 ? base : vertices_mm;
  for (Eigen::Index k = 0; k < weights.size() && k < static_cast<Eigen::Index>(expressions.size()); ++k) {
    if (weights(k) == 0) continue;
    const MeshExpression& e = expressions[static_cast<size_t>(k)];
    for (size_t j = 0; j < e.vertices.size(); ++j)
      shape.row(e.vertices[j]) += weights(k) * e.displacement_mm.row(static_cast<Eigen::Index>(j));
  }
  return shape;
}

FaceMesh3d ReadFaceMesh3d(std::istream& in, const std::string& name) {
  FaceMesh3d mesh;
  std::string text;
  CommentedLineReader lines(in);
  auto ints = [&](int count, const std::string& what) {
    if (!lines.Next(&text)) Fail(name, lines.line_number(), "the file ends inside " + what);
    std::istringstream fields(text);
    std::vector<long> values(static_cast<size_t>(count));
    for (long& v : values)
      if (!(fields >> v)) Fail(name, lines.line_number(), "expected " + std::to_string(count) + " integers in " + what);
    return values;
  };
  if (!lines.Next(&text) || text != "hemiface-face3d-mesh 1")
    Fail(name, lines.line_number(), "not a hemiface face mesh (expected 'hemiface-face3d-mesh 1')");
  int n = 0;
  auto vertex = [&](long v) {
    if (v < 0 || v >= n) Fail(name, lines.line_number(), "vertex " + std::to_string(v) + " is not in the mesh");
    return static_cast<int>(v);
  };
  while (lines.Next(&text)) {
    std::istringstream fields(text);
    std::string key;
    fields >> key;
    if (key == "vertices") {
      if (!(fields >> n) || n < 3 || n > 1000000) Fail(name, lines.line_number(), "bad vertex count");
      mesh.vertices_mm.resize(n, 3);
      for (int i = 0; i < n; ++i) {
        const std::vector<long> v = ints(3, "the vertices");
        mesh.vertices_mm.row(i) = HeadFromIct(static_cast<double>(v[0]), static_cast<double>(v[1]), static_cast<double>(v[2]), kMmPerUnit);
      }
    } else if (key == "quads") {
      int count = 0;
      if (!(fields >> count) || count < 1 || n == 0) Fail(name, lines.line_number(), "bad quad count (or no vertices before it)");
      for (int q = 0; q < count; ++q) {
        const std::vector<long> v = ints(4, "the quads");
        mesh.triangles.push_back({vertex(v[0]), vertex(v[1]), vertex(v[2])});
        mesh.triangles.push_back({vertex(v[0]), vertex(v[2]), vertex(v[3])});
      }
    } else if (key == "mirror") {
      while (static_cast<int>(mesh.mirror.size()) < n) {
        if (!lines.Next(&text)) Fail(name, lines.line_number(), "the file ends inside the mirror list");
        std::istringstream values(text);
        for (long v; values >> v;) mesh.mirror.push_back(vertex(v));
      }
    } else if (key == "landmarks") {
      for (long v; fields >> v;) mesh.landmark_vertex.push_back(vertex(v));
    } else if (key == "strip") {
      FaceMesh3d::Strip strip;
      if (!(fields >> strip.point)) Fail(name, lines.line_number(), "bad strip line");
      for (long v; fields >> v;) strip.vertices.push_back(vertex(v));
      if (strip.vertices.empty()) Fail(name, lines.line_number(), "a strip without vertices");
      mesh.strips.push_back(strip);
    } else if (key == "expression") {
      MeshExpression e;
      int count = 0;
      if (!(fields >> e.name >> count) || count < 0 || count > n) Fail(name, lines.line_number(), "bad expression line");
      e.displacement_mm.resize(count, 3);
      long previous = -1;
      for (int j = 0; j < count; ++j) {
        const std::vector<long> v = ints(4, "expression " + e.name);
        previous += v[0];
        e.vertices.push_back(vertex(previous));
        e.displacement_mm.row(j) = HeadFromIct(static_cast<double>(v[1]), static_cast<double>(v[2]), static_cast<double>(v[3]), kMmPerUnit);
      }
      mesh.expressions.push_back(std::move(e));
    } else {
      Fail(name, lines.line_number(), "unknown line '" + key + "'");
    }
  }
  if (n == 0 || mesh.triangles.empty()) Fail(name, lines.line_number(), "no vertices or no quads");
  if (static_cast<int>(mesh.mirror.size()) != n) Fail(name, lines.line_number(), "the mirror list does not cover every vertex");
  if (mesh.landmark_vertex.size() != 68) Fail(name, lines.line_number(), "expected 68 landmark vertices");
  for (const auto& strip : mesh.strips)
    if (strip.point < 0 || strip.point > 16) Fail(name, lines.line_number(), "a strip of a point that is not on the jaw");
  mesh.borders = BorderLoops(mesh.triangles);
  return mesh;
}

const FaceMesh3d& BuiltinFaceMesh3d() {
  static const FaceMesh3d mesh = [] {
    std::istringstream in(std::string(reinterpret_cast<const char*>(kFace3dMesh), kFace3dMeshSize));
    return ReadFaceMesh3d(in, "face3d_mesh.txt");
  }();
  return mesh;
}

void AddFace3dExpressions(const std::string& face3d_dir, FaceMesh3d* mesh) {
  namespace fs = std::filesystem;
  const fs::path shapes = fs::path(face3d_dir) / "face_mesh_shapes";
  std::error_code ec;
  if (!fs::is_directory(shapes, ec))
    throw Error(ErrorKind::kInput, "face3d folder '" + face3d_dir + "' has no face_mesh_shapes folder");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(shapes))
    if (entry.path().extension() == ".txt" && entry.path().stem().string().rfind("identity", 0) != 0) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  const Eigen::Index n = mesh->vertices_mm.rows();
  for (const fs::path& file : files) {
    std::ifstream in(file);
    MeshExpression e;
    e.name = file.stem().string();
    std::vector<Eigen::RowVector3d> rows;
    std::string line;
    int line_no = 0, vertex = 0;
    while (std::getline(in, line)) {
      ++line_no;
      if (line.empty() || line[0] == '#') continue;
      std::istringstream xyz(line);
      double x = 0, y = 0, z = 0;
      if (!(xyz >> x >> y >> z) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
        Fail(file.string(), line_no, "expected three numbers");
      if (vertex >= n) Fail(file.string(), line_no, "more rows than the mesh's " + std::to_string(n) + " vertices");
      if (x != 0 || y != 0 || z != 0) {
        e.vertices.push_back(vertex);
        rows.push_back(HeadFromIct(x, y, z, kMmPerCm));
      }
      ++vertex;
    }
    if (vertex != n) Fail(file.string(), line_no, "has " + std::to_string(vertex) + " rows, the mesh " + std::to_string(n) + " vertices");
    e.displacement_mm.resize(static_cast<Eigen::Index>(rows.size()), 3);
    for (size_t j = 0; j < rows.size(); ++j) e.displacement_mm.row(static_cast<Eigen::Index>(j)) = rows[j];
    const int existing = mesh->ExpressionIndex(e.name);
    if (existing >= 0)
      mesh->expressions[static_cast<size_t>(existing)] = std::move(e);
    else
      mesh->expressions.push_back(std::move(e));
  }
}

}  // namespace hemiface
