#include "backends/common/face_detector.h"

#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>
#include <dlib/revision.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <thread>

#include "backends/common/model_cache.h"
#include "framework/geometry/procrustes.h"
#include "framework/util/file_hash.h"

namespace hemiface {
namespace {

// In confirmation windows the face is scaled to about this many pixels (HOG window is 80),
// and only the first kConfirmPyramidLevels levels of the window's HOG pyramid are scanned: at
// 88 px the face is found at the first level (88 px) or the next (73 px, pyramid_down<6>);
// the levels after those look for faces of 61 px and less, smaller than a tracked face in a
// window two of its boxes wide. Until 2026-12-16: 100 px and every level, 2.5 times the CPU
// time per confirmation, for the same verdicts on seven of the nine shared videos
// (bench/README.md, "Face confirmation").
constexpr double kConfirmFacePixels = 88.0;
constexpr unsigned long kConfirmPyramidLevels = 2;

// dlib builds its frontal face detector by decoding a compressed model compiled into it,
// which takes about 0.3 s; read back from its plain serialisation it takes 2 ms. So the
// process decodes it once, and keeps the plain form in the model cache (framework/
// model_cache.h) for the next process, behind its SHA-256 (a damaged file is decoded anew).
dlib::frontal_face_detector LoadFrontalFaceDetector() {
  const std::string name = "frontal_face_detector-" + std::to_string(DLIB_MAJOR_VERSION) + "." +
                           std::to_string(DLIB_MINOR_VERSION) + "." + std::to_string(DLIB_PATCH_VERSION) + ".dat";
  if (const auto file = MappedFile::Open(CachePath("dlib-detector", name)); file && file->size() > 65) {
    const std::string sha(file->data(), 64);
    const std::string plain(file->data() + 65, file->size() - 65);
    if (file->data()[64] == '\n' && Sha256OfBytes(plain) == sha) {
      try {
        std::istringstream in(plain);
        dlib::frontal_face_detector detector;
        dlib::deserialize(detector, in);
        return detector;
      } catch (const dlib::serialization_error&) {
      }
    }
  }
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  std::ostringstream out;
  dlib::serialize(detector, out);
  StoreInCache("dlib-detector", name, Sha256OfBytes(out.str()) + "\n" + out.str());
  return detector;
}

// The detector the process loaded, read by every FaceDetector; each scans with its own copy
// of its scanner (which keeps the image's HOG pyramid).
const dlib::frontal_face_detector& FrontalFaceDetectorPrototype() {
  static const dlib::frontal_face_detector prototype = LoadFrontalFaceDetector();
  return prototype;
}

}  // namespace

// dlib's object_detector::operator() (dlib/image_processing/object_detector.h), with its five
// filters (the face frontal, turned left, right, ...) scanned over two threads: the HOG
// pyramid is computed once, each filter's scan is a const, independent pass over it, and the
// detections are gathered in dlib's order before the same sort and non-maximum suppression,
// so the faces found are dlib's, to the bit. The scans are about 60% of a detection; a
// tracker's periodic confirmation spends them in the thread the tracker runs in.
struct FaceDetector::Impl {
  using Scanner = dlib::frontal_face_detector::image_scanner_type;
  Impl() {
    scanner.copy_configuration(detector.get_scanner());
    confirm_scanner.copy_configuration(detector.get_scanner());
    confirm_scanner.set_max_pyramid_levels(kConfirmPyramidLevels);
  }

  const dlib::frontal_face_detector& detector = FrontalFaceDetectorPrototype();
  Scanner scanner;          // loaded with each image: it keeps the pyramid
  Scanner confirm_scanner;  // the same, for confirmation windows: their first levels only

  template <typename Image>
  void Detect(Scanner& image_scanner, const Image& image, double adjust_threshold, std::vector<dlib::rect_detection>* found) {
    image_scanner.load(image);
    const unsigned long filters = detector.num_detectors();
    std::vector<std::vector<dlib::rect_detection>> per_filter(filters);
    // The filters cost unequal times, so each thread takes the next one not yet taken.
    std::atomic<unsigned long> next{0};
    auto scan = [&] {
      std::vector<std::pair<double, dlib::rectangle>> dets;
      for (unsigned long i = next++; i < filters; i = next++) {
        const auto& w = detector.get_processed_w(i);
        const double thresh = w.w(image_scanner.get_num_dimensions());
        image_scanner.detect(w.get_detect_argument(), dets, thresh + adjust_threshold);
        for (const auto& d : dets) per_filter[i].push_back({d.first - thresh, i, d.second});
      }
    };
    if (filters > 1) {
      std::thread helper(scan);
      scan();
      helper.join();
    } else {
      scan();
    }
    std::vector<dlib::rect_detection> all;
    for (const auto& dets : per_filter) all.insert(all.end(), dets.begin(), dets.end());
    if (filters > 1) std::sort(all.rbegin(), all.rend());
    found->clear();
    const dlib::test_box_overlap& overlaps = detector.get_overlap_tester();
    for (const dlib::rect_detection& d : all) {
      const bool suppressed =
          std::any_of(found->begin(), found->end(), [&](const dlib::rect_detection& kept) { return overlaps(kept.rect, d.rect); });
      if (!suppressed) found->push_back(d);
    }
  }
};

double IoU(const FaceBox& a, const FaceBox& b) {
  const double ix = std::max(0.0, std::min(a.cx + a.side / 2, b.cx + b.side / 2) - std::max(a.cx - a.side / 2, b.cx - b.side / 2));
  const double iy = std::max(0.0, std::min(a.cy + a.side / 2, b.cy + b.side / 2) - std::max(a.cy - a.side / 2, b.cy - b.side / 2));
  const double inter = ix * iy;
  return inter / (a.side * a.side + b.side * b.side - inter);
}

const FaceBox* BestOverlap(const std::vector<FaceBox>& boxes, const FaceBox& expected, double min_iou) {
  const FaceBox* best = nullptr;
  double best_iou = min_iou;
  for (const FaceBox& b : boxes) {
    const double iou = IoU(b, expected);
    if (iou >= best_iou) {
      best_iou = iou;
      best = &b;
    }
  }
  return best;
}

FaceBox FaceBoxRelation::Apply(const Points& points) const {
  const Eigen::Vector2d c = Centroid(points);
  const double size = RmsSize(points);
  return {c.x() + dx * size, c.y() + dy * size, side * size, 0.0};
}

Points FaceBoxRelation::Place(const FaceBox& box, const Points& unit_shape) const {
  const double size = box.side / side;
  const Eigen::RowVector2d centre(box.cx - dx * size, box.cy - dy * size);
  return (unit_shape * size).rowwise() + centre;
}

FaceBoxRelation MeasureFaceBoxRelation(FaceDetector* detector, const std::vector<cv::Mat>& images,
                                       const std::vector<Points>& shapes,
                                       std::vector<std::optional<FaceBox>>* detections) {
  constexpr double kMinIoU = 0.3;
  const FaceBoxRelation prior;
  double sum_dx = 0, sum_dy = 0, sum_side = 0;
  int faces = 0;
  if (detections) detections->assign(std::min(images.size(), shapes.size()), std::nullopt);
  for (size_t i = 0; i < images.size() && i < shapes.size(); ++i) {
    const std::vector<FaceBox> boxes = detector->DetectAll(images[i]);
    const FaceBox* best = BestOverlap(boxes, prior.Apply(shapes[i]), kMinIoU);
    if (!best) continue;
    if (detections) (*detections)[i] = *best;
    const Eigen::Vector2d c = Centroid(shapes[i]);
    const double size = RmsSize(shapes[i]);
    sum_dx += (best->cx - c.x()) / size;
    sum_dy += (best->cy - c.y()) / size;
    sum_side += best->side / size;
    ++faces;
  }
  if (faces == 0) return prior;
  FaceBoxRelation relation;
  relation.dx = sum_dx / faces;
  relation.dy = sum_dy / faces;
  relation.side = sum_side / faces;
  relation.faces = faces;
  return relation;
}

bool FaceDetectorOptions::Check(std::string* error, const std::string& prefix) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = prefix + ": " + what;
    return false;
  };
  if (face != "largest" && face != "center" && face != "leftmost" && face != "rightmost")
    return fail("face must be one of largest, center, leftmost, rightmost; got '" + face + "'");
  if (upsample < 0 || upsample > 2) return fail("detect_upsample must be in [0, 2], got " + std::to_string(upsample));
  if (!std::isfinite(threshold)) return fail("detect_threshold must be finite");
  return true;
}

FaceDetector::FaceDetector(const FaceDetectorOptions& options) : options_(options), impl_(std::make_unique<Impl>()) {}
FaceDetector::~FaceDetector() = default;

std::vector<FaceBox> FaceDetector::DetectScaled(const cv::Mat& image, double scale, double offset_x, double offset_y,
                                                bool confirming) {
  cv::Mat scaled;
  if (scale != 1.0) {
    cv::resize(image, scaled, cv::Size(), scale, scale, scale < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
  } else {
    scaled = image;
  }
  Impl::Scanner& scanner = confirming ? impl_->confirm_scanner : impl_->scanner;
  std::vector<dlib::rect_detection> found;
  if (scaled.channels() == 1) {
    impl_->Detect(scanner, dlib::cv_image<unsigned char>(scaled), options_.threshold, &found);
  } else {
    impl_->Detect(scanner, dlib::cv_image<dlib::bgr_pixel>(scaled), options_.threshold, &found);
  }
  std::vector<FaceBox> boxes;
  for (const dlib::rect_detection& d : found) {
    const dlib::rectangle& r = d.rect;
    const double cx = 0.5 * (r.left() + r.right()), cy = 0.5 * (r.top() + r.bottom());
    const double side = 0.5 * (r.width() + r.height());
    boxes.push_back({cx / scale + offset_x, cy / scale + offset_y, side / scale, d.detection_confidence});
  }
  return boxes;
}

std::vector<FaceBox> FaceDetector::DetectAll(const cv::Mat& image) {
  return DetectScaled(image, std::pow(2.0, options_.upsample), 0, 0, false);
}

bool FaceDetector::Detect(const cv::Mat& image, FaceBox* chosen) {
  const std::vector<FaceBox> boxes = DetectAll(image);
  if (boxes.empty()) return false;
  if (boxes.size() > 1) ++several_faces_;
  auto key = [&](const FaceBox& b) {
    if (options_.face == "center") return -std::hypot(b.cx - image.cols / 2.0, b.cy - image.rows / 2.0);
    if (options_.face == "leftmost") return -b.cx;
    if (options_.face == "rightmost") return b.cx;
    return b.side;  // largest
  };
  *chosen = *std::max_element(boxes.begin(), boxes.end(), [&](const FaceBox& a, const FaceBox& b) { return key(a) < key(b); });
  return true;
}

bool FaceDetector::Confirm(const cv::Mat& image, const FaceBox& expected, double min_iou, double* score) {
  // The face moves far less than half a box between confirmations; a window two boxes wide
  // keeps confirmation cheap.
  const double half = expected.side;
  const cv::Rect window = cv::Rect(static_cast<int>(expected.cx - half), static_cast<int>(expected.cy - half),
                                   static_cast<int>(2 * half), static_cast<int>(2 * half)) &
                          cv::Rect(0, 0, image.cols, image.rows);
  if (window.width < 16 || window.height < 16) return false;
  const double scale = kConfirmFacePixels / expected.side;
  for (const FaceBox& b : DetectScaled(image(window), scale, window.x, window.y, true)) {
    if (IoU(b, expected) >= min_iou) {
      if (score) *score = b.score;
      return true;
    }
  }
  return false;
}

}  // namespace hemiface
