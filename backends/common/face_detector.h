#pragma once
// Face detection shared by the trackers: dlib's HOG frontal face detector (Dalal & Triggs
// features, 80 px window), behind an interface with no dlib type so that only
// face_detector.cc pays dlib's compile cost.

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "framework/geometry/landmarks.h"
#include "framework/util/binary_io.h"

namespace hemiface {

// A square face box in image pixels and the detector's score for it (0 at its threshold).
struct FaceBox {
  double cx = 0, cy = 0, side = 0;
  double score = 0;
};

// Intersection over union of two boxes.
double IoU(const FaceBox& a, const FaceBox& b);

// The box of `boxes` overlapping `expected` most, if that IoU is >= min_iou; else nullptr.
const FaceBox* BestOverlap(const std::vector<FaceBox>& boxes, const FaceBox& expected, double min_iou);

// Where the detector puts its box relative to a face's landmarks, in units of the
// landmarks' RMS size: box centre = centroid + (dx, dy) * size, box side = side * size.
// Trackers use it both ways: to start a model from a detection, and to hand a predictor the
// box the detector would have given for the previous frame's landmarks.
// The defaults are dlib's HOG detector on iBUG-68 faces, measured by
// bench/dlib_box_relation_bench on 529 faces of ../shared/data/faces68/train (every 3rd image
// with one detection): dx = -0.008 (sd 0.09), dy = -0.143 (sd 0.12), side = 2.825 (sd 0.24).
struct FaceBoxRelation {
  double dx = -0.008, dy = -0.143, side = 2.825;
  int faces = 0;  // faces it was measured on; 0 for the defaults

  FaceBox Apply(const Points& points) const;
  // `unit_shape` (centred, unit RMS size, upright) placed at the face in `box`.
  Points Place(const FaceBox& box, const Points& unit_shape) const;
};

class FaceDetector;

// The relation measured on images with known landmarks: for each image, the detection
// (full frame) whose box overlaps the landmarks' expected box best, IoU >= 0.3; images with
// none are skipped. Returns the defaults (faces = 0) when no image had a detection.
// `detections`, when given, gets that detection per image (nullopt where there was none).
FaceBoxRelation MeasureFaceBoxRelation(FaceDetector* detector, const std::vector<cv::Mat>& images,
                                       const std::vector<Points>& shapes,
                                       std::vector<std::optional<FaceBox>>* detections = nullptr);

struct FaceDetectorOptions {
  // Which face to take when several are detected: largest, center (nearest the image
  // centre), leftmost or rightmost (in the image).
  std::string face = "largest";
  // Times the frame is doubled in size before full-frame detection (finds faces < 80 px).
  int upsample = 0;
  // Added to the HOG detector's threshold (negative finds more, less certain faces).
  double threshold = 0.0;

  // `prefix` names the owner in the message ("dlib: face must be ...").
  bool Check(std::string* error, const std::string& prefix) const;
};

class FaceDetector {
 public:
  explicit FaceDetector(const FaceDetectorOptions& options);
  ~FaceDetector();
  FaceDetector(const FaceDetector&) = delete;
  FaceDetector& operator=(const FaceDetector&) = delete;

  // Every face in a BGR or grey 8-bit image, whole frame.
  std::vector<FaceBox> DetectAll(const cv::Mat& image);
  // The face chosen by options.face; false when there is none.
  bool Detect(const cv::Mat& image, FaceBox* chosen);
  // How many Detect calls found more than one face (options.face chose among them).
  int64_t detections_with_several_faces() const { return several_faces_; }
  // Looks for a face overlapping `expected` (IoU >= min_iou) in a window two boxes wide
  // around it, scaled so the face is about 88 px, at the two pyramid levels
  // where such a face is found (cheap; used to confirm a tracked face).
  // On success sets *score to the detection's score.
  bool Confirm(const cv::Mat& image, const FaceBox& expected, double min_iou, double* score);

  const FaceDetectorOptions& options() const { return options_; }

  // Its run count, for a tracker's SaveState / RestoreState (framework/core/tracker.h); the
  // detector keeps nothing else from one image to the next.
  void SaveState(BinaryWriter* out) const { out->Value<int64_t>(several_faces_); }
  void RestoreState(BinaryReader* in) { several_faces_ = in->Value<int64_t>("detections with several faces"); }

 private:
  // `confirming` scans with the confirmation scanner (the first levels of the pyramid only).
  std::vector<FaceBox> DetectScaled(const cv::Mat& image, double scale, double offset_x, double offset_y, bool confirming);

  struct Impl;
  FaceDetectorOptions options_;
  std::unique_ptr<Impl> impl_;
  int64_t several_faces_ = 0;
};

}  // namespace hemiface
