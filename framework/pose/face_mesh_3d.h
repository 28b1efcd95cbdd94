#pragma once
// FaceMesh3d: the narrow-face mesh of ICT-FaceKit (USC ICT, MIT licence), for rendering 3-D
// phantoms: the neutral face's 6,706 vertices and their triangles, in the head frame of
// face_model_3d.h (x toward the subject's left, y down, z into the head, mm), the 68 iBUG
// landmarks' vertices, each jaw landmark's cross-section (where a tracker puts the point on
// the visible outline) and expression blendshapes as sparse per-vertex displacements.
//
// The built-in mesh is derived by scripts/derive_face_mesh.py into
// framework/pose/data/face3d_mesh.txt (licence beside it) and embedded in the library. It holds
// the 11 expressions the pose step fits; AddFace3dExpressions adds all 57 from a face3d
// folder (../shared/data/face3d).

#include <Eigen/Core>
#include <array>
#include <istream>
#include <string>
#include <vector>

#include "framework/geometry/landmarks.h"

namespace hemiface {

// An expression blendshape at weight 1: the vertices it moves and by how much (mm).
struct MeshExpression {
  std::string name;
  std::vector<int> vertices;
  Points3 displacement_mm;  // one row per entry of `vertices`
};

struct FaceMesh3d {
  Points3 vertices_mm;                       // neutral face, head frame
  std::vector<std::array<int, 3>> triangles;  // counter-clockwise seen from outside the face
  std::vector<int> mirror;                    // each vertex's mirror partner (x -> -x)
  std::vector<int> landmark_vertex;           // the 68 iBUG points' vertices
  // Jaw landmark `point`'s cross-section: the vertices among which the visible outline
  // crosses it (every jaw point but the chin).
  struct Strip {
    int point = -1;
    std::vector<int> vertices;
  };
  std::vector<Strip> strips;
  std::vector<MeshExpression> expressions;
  // The mesh's borders, each a loop of vertices in order, the longest first: the outer one
  // (hairline, ears, below the chin) and the holes (eyes, mouth), where the face meets the
  // rest of the photo.
  std::vector<std::vector<int>> borders;

  int ExpressionIndex(const std::string& name) const;  // -1 if absent
  // The neutral face plus expressions at `weights` (one per entry of `expressions`; a shorter
  // vector leaves the rest at 0), added to `base` (vertices_mm when empty).
  Points3 Shape(const Eigen::VectorXd& weights, const Points3& base = Points3()) const;
};

// Reads the text format of scripts/derive_face_mesh.py. `name` stands for the file in
// messages. Throws Error(kModel) naming the line.
FaceMesh3d ReadFaceMesh3d(std::istream& in, const std::string& name);

// The built-in mesh (embedded; parsed once, thread safe).
const FaceMesh3d& BuiltinFaceMesh3d();

// Adds (or replaces) every expression of a face3d folder: face_mesh_shapes/NAME.txt of each
// expression (not the identities), displacements in cm in ICT's axes. Throws Error(kInput)
// when the folder has no face_mesh_shapes, Error(kModel) for a malformed file.
void AddFace3dExpressions(const std::string& face3d_dir, FaceMesh3d* mesh);

}  // namespace hemiface
