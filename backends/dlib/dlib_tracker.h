#pragma once
// The dlib tracker: dlib's HOG frontal face detector plus its 68-point shape predictor
// (ensemble of regression trees, Kazemi & Sullivan 2014). No dlib type appears here; dlib
// headers are included by one .cc only (they cost ~15 s of compile per file).
//
// Tracking policy:
//   * HOG detection on the whole frame on the first frame, on every still photo and
//     whenever the face is lost; the face is chosen by `face` when several are present.
//   * Otherwise the shape predictor starts from a box derived from the previous frame's
//     landmarks (dlib's box-to-landmarks relation, measured on 300-W faces); a fresh
//     detection is refined through the same relation until the box settles, so detected and tracked frames
//     are consistent.
//   * Loss: every `verify_interval` frames, and at once whenever the face's appearance
//     changes (normalised cross-correlation of an upright 32x32 grey face patch with the
//     patch at the last confirmation < 0.6), the detector runs in a window around the tracked
//     face and must find a face overlapping the tracked box (IoU >= 0.3); and every frame
//     the landmarks must pass sanity checks (centroid inside the image, size >= 8 px RMS,
//     size change <= 30% and centroid jump <= 1 face size from the previous frame). On loss
//     the same frame is re-detected on the whole image; if no face is found the frame is
//     reported success = 0.
//   * Every prediction is the mean of `box_samples` predictions from boxes about the box,
//     and with `mirror` of those on the mirrored frame too; with `chimeric`, each half of
//     the face is then read again from its chimera.
//   * confidence = 1 / (1 + exp(-s)), s = HOG score of the latest detection that confirmed
//     this face (0.5 at the detector's threshold).

#include <memory>
#include <string>

#include "framework/core/tracker.h"

namespace hemiface {

struct DlibTrackerOptions {
  // Debian package libdlib-data. Its training data (iBUG 300-W) forbids commercial use.
  std::string model_path = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
  // Which face to take when several are detected: largest, center (nearest the image
  // centre), leftmost or rightmost (in the image).
  std::string face = "largest";
  // Frames between verification detections around the tracked face (1 = every frame).
  int verify_interval = 10;
  // Times the frame is doubled in size before full-frame detection (finds faces < 80 px).
  int detect_upsample = 0;
  // Added to the HOG detector's threshold (negative finds more, less certain faces).
  double detect_threshold = 0.0;
  // Detect on every frame instead of tracking (slow; for comparison).
  bool detect_every_frame = false;
  // Boxes the shape predictor runs from, landmarks averaged (a box ensemble): 1 = the box
  // alone; 5 = also the box shifted by kBoxShift of its side left, right, up and down; 7 =
  // also scaled by 1 +- kBoxShift. dlib's predictor samples single pixels at positions set by
  // the box, so its landmarks jump with sub-pixel changes of the image or box; the average
  // of boxes placed symmetrically about the box is steadier, at 5 or 7 times the predictor's
  // cost (docs/trackers.md, "Box ensemble").
  int box_samples = 1;
  static constexpr double kBoxShift = 0.02;
  // Also predict on the mirrored frame, from the mirrored box, take those points back with
  // their partners (framework MirroredLandmarks) and average the two. The tracker becomes
  // mirror-equivariant: it cannot add an asymmetry of its own that favours one side of the
  // image. Twice the predictor's cost (docs/trackers.md, "Mirror averaging").
  bool mirror = false;
  // Read each half's points from a chimera: the frame with the half of the face on one side of
  // its midline (fitted to the eyes and nose of the prediction) kept and the other half
  // replaced by its mirror image (backends/common/chimeric_face.h). A generic model's shape prior
  // pulls a one-sided expression toward symmetry; on a chimera the true shape is symmetric.
  // With `mirror` each chimera's prediction is mirror-averaged too. Three times the
  // predictor's cost. An experiment of issue 18, not a command-line option: it
  // reads more of a one-sided phantom expression but is less accurate on photos
  // (docs/asymmetric_model.md, "Chimeric faces").
  bool chimeric = false;

  bool Check(std::string* error) const;
};

// Loads the model. Throws Error(kModel) if the file is missing or not a dlib shape predictor
// with 68 points.
std::unique_ptr<Tracker> CreateDlibTracker(const DlibTrackerOptions& options);

}  // namespace hemiface
