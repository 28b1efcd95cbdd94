#pragma once
// 3-D validation phantoms: one real face photo turned into a head that turns in 3-D and makes
// one-sided expressions of a 3-D face model, with its ground truth known because it is made.
//
// From the photo and its 68 landmarks (once): the head pose, identity and expression of the
// landmark model (FaceModel3d) are fitted to the landmarks (HeadPoseFitter, jaw on the
// outline); the face mesh (FaceMesh3d) is bent so that its landmark vertices land on the
// landmarks' rays at the model's depth (the mesh's own expressions for the fitted weights,
// then a 3-D radial-basis interpolation, phi(r) = r with an affine part, of what is left);
// each vertex takes its texture from where it lies in the photo (where the photo does not see
// the face, its places are filled in smoothly from the seen ones around). The mesh is then made mirror-symmetric
// (each vertex averaged with its partner's reflection), so that all of a frame's asymmetry
// is the injected one.
//
// Per frame: the symmetric face plus the frame's blendshape weights, turned to the frame's
// angles (relative to the camera ray through the face, as HeadPose reports them) at the
// photo's head position, rendered with perspective, a z-buffer and bilinear sampling of the
// photo. The photo outside the face (hair, ears, neck, background) is warped piecewise-
// affinely with the mesh's borders (its outline and the eye and mouth openings), fixed at
// the image's edges, so that it joins the face where the face does not hide it.
//
// Ground truth per frame, computed from the mesh, never by a hemiface measure:
//  * landmarks as a tracker places them: the landmark vertices projected, and each jaw point
//    on the visible outline (the vertex of its cross-section lying outermost in the image,
//    softened over the vertices within a fraction of a pixel of it so the point moves
//    smoothly);
//  * the pose (pose_Tx .. pose_Rz, HeadPose's conventions);
//  * the injected asymmetry: InjectedAsymmetry (phantom_2d.h) of the blendshapes' displacement of
//    the 68 landmark vertices in the head frame, seen from the front (x, y).

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "framework/geometry/head_pose.h"
#include "framework/geometry/landmark_scheme.h"
#include "framework/geometry/landmarks.h"
#include "framework/geometry/piecewise_affine.h"
#include "framework/phantom/phantom_script.h"
#include "framework/pose/face_mesh_3d.h"
#include "framework/pose/face_model_3d.h"

namespace hemiface {

struct Phantom3dOptions {
  bool symmetrise = true;             // see above
  double silhouette_softness_px = 0.5;  // the jaw outline's softening
  int border_step = 1;                  // every this many border vertices drives the background warp
  double hidden_tolerance_mm = 4;       // a photo vertex farther than this behind the surface is hidden
};

struct Phantom3dFrame {
  cv::Mat image;                // the photo's size and type
  cv::Mat face_mask;            // CV_8U: 255 where the rendered face is seen
  Points landmarks;             // 68 x 2, as a tracker places them
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();  // pose_Tx, pose_Ty, pose_Tz
  Eigen::Vector3d euler = Eigen::Vector3d::Zero();           // pose_Rx, pose_Ry, pose_Rz (radians)
  double injected_asymmetry = 0;
  int hidden_landmarks = 0;     // landmark vertices (not on the jaw) the face itself hides
};

class Phantom3dRenderer {
 public:
  // `mesh` and `model` must outlive the renderer. Throws Error(kData) when the landmarks are
  // not 68 finite points or the fit fails ("the photo's landmarks could not be fitted: ...").
  Phantom3dRenderer(cv::Mat photo, Points photo_landmarks, const FaceMesh3d& mesh, const FaceModel3d& model,
                    const Phantom3dOptions& options = Phantom3dOptions());

  // The frame at `euler` (radians, relative to the camera ray) with blendshape `weights`
  // (one per mesh.expressions entry; missing ones 0). Thread safe (const).
  // `pan_px` moves the head across the image by that many pixels at its distance.
  Phantom3dFrame Render(const Eigen::Vector3d& euler, const Eigen::VectorXd& weights,
                        const Eigen::Vector2d& pan_px = Eigen::Vector2d::Zero()) const;

  // The fit to the photo: pose, residual, share of vertices the photo hides, ...
  nlohmann::json Describe() const;
  const Camera& camera() const { return camera_; }
  const Eigen::Vector3d& photo_euler() const { return photo_euler_; }

 private:
  // The frame's camera-frame vertices for a head-frame shape at `euler`.
  Points3 Place(const Points3& shape, const Eigen::Vector3d& position, const Eigen::Vector3d& euler, Eigen::Matrix3d* rotation) const;
  Points TrackerLandmarks(const Points3& camera_points, const Eigen::Matrix3d& rotation) const;

  cv::Mat photo_;
  const FaceMesh3d& mesh_;
  Phantom3dOptions options_;
  LandmarkScheme scheme_;
  Camera camera_;
  Points3 base_;               // the symmetric (or photo's) face, head frame, mm
  Points uv_;                  // each vertex's place in the photo, px
  Eigen::Vector3d head_position_ = Eigen::Vector3d::Zero();  // the landmark centroid, camera frame
  Eigen::Vector3d centroid_ = Eigen::Vector3d::Zero();       // ... and in the head frame
  Eigen::Vector3d photo_euler_ = Eigen::Vector3d::Zero();
  Points base_front_;          // the landmark vertices of base_, x and y (the frontal neutral)
  std::vector<Eigen::Vector3d> strip_outward_;  // per mesh strip: outward in the head frame
  // The background warp: border vertices (every border_step-th) and 8 image-edge points.
  std::vector<int> warp_vertices_;
  Points warp_source_;         // their photo positions (edge points last)
  std::vector<Triangle> warp_triangles_;
  double fit_residual_ = 0, hidden_share_ = 0;
};

// A script's expressions as the mesh's blendshapes, on the subject's side (_L left, _R
// right): smile -> mouthSmile, brow -> browInnerUp and browOuterUp, eye_close -> eyeBlink,
// mouth_pull -> mouthStretch; blend NAME=W -> NAME. One weight per mesh.expressions entry.
// requires: CheckPhantom3dScript passed for the script of `state`.
Eigen::VectorXd Phantom3dWeights(const PhantomState& state, const FaceMesh3d& mesh);

// Throws Error(kData) "'SOURCE' line N: ..." for a blendshape the mesh does not have or an
// amount above 1 (a blendshape's full weight).
void CheckPhantom3dScript(const PhantomScript& script, const FaceMesh3d& mesh, const std::string& source_name);

// The frame a script's state shows: its angles, blendshapes and pan (the head moved across
// the image by that many pixels at its distance).
Phantom3dFrame RenderPhantom3dState(const Phantom3dRenderer& renderer, const FaceMesh3d& mesh, const PhantomState& state);

}  // namespace hemiface
