#pragma once
// A faster evaluator for dlib's trained shape predictor files (ensemble of regression trees,
// Kazemi & Sullivan 2014), for the dlib backend only.
//
// Why: dlib::shape_predictor adds each of its 7,500 tree leaves (15 cascades x 500 trees, 136
// floats each) through dlib's matrix expression machinery; that bookkeeping, not the
// arithmetic, takes most of its ~2 ms per face here. This class reads the same model file,
// keeps every cascade's splits and leaves in flat arrays and sums the leaves in the same
// order, so before rounding its shape is identical to dlib's. It also keeps the sub-pixel
// landmark positions that dlib rounds to whole pixels (rounding adds ~0.3 px RMS noise per
// coordinate to every asymmetry value).

#include <dlib/image_processing/shape_predictor.h>
#include <dlib/opencv/cv_image.h>

#include <cmath>
#include <istream>
#include <memory>
#include <string>
#include <vector>

#include "backends/common/face_detector.h"
#include "backends/common/model_cache.h"
#include "framework/geometry/landmarks.h"

namespace hemiface {

// The square dlib box of `box`, corners rounded to whole pixels: the one box the dlib tracker
// hands its predictor and the dlib trainer trains on, so both round alike.
inline dlib::rectangle ToDlibRectangle(const FaceBox& box) {
  const double h = box.side / 2;
  return dlib::rectangle(std::lround(box.cx - h), std::lround(box.cy - h), std::lround(box.cx + h), std::lround(box.cy + h));
}

class FlatShapePredictor {
 public:
  FlatShapePredictor() = default;
  // Not copyable: each cascade's `leaves` points into its own or the mapped storage.
  FlatShapePredictor(const FlatShapePredictor&) = delete;
  FlatShapePredictor& operator=(const FlatShapePredictor&) = delete;

  // Reads a dlib shape_predictor serialisation (format version 1). Throws std::exception
  // (dlib::serialization_error or std::runtime_error) if the stream is not one; counts are
  // checked against the bytes left before anything is allocated for them, and shape, leaf
  // and offset values must be within +-1000 face box sizes.
  void Load(std::istream& in);

  // The loaded model in hemiface's flat form ("hemiface flat shape predictor", version 1;
  // this machine's byte order), which LoadFlat maps instead of parsing: the cache of
  // backends/dlib/dlib_tracker.cc. `source_sha256` is recorded in it.
  std::string SerializeFlat(const std::string& source_sha256) const;
  // What SerializeFlat wrote, in `file`, which the predictor keeps mapped: its leaves are read
  // in place. Throws std::runtime_error if it is not one, was made from another model than
  // `source_sha256`, or its counts, offsets or indices do not fit together or in the file.
  void LoadFlat(std::shared_ptr<const MappedFile> file, const std::string& source_sha256);

  int num_parts() const { return static_cast<int>(initial_shape_.size() / 2); }

  // Landmarks in image pixel coordinates, not rounded. Thread safe (const, no shared state).
  Points Predict(const dlib::cv_image<dlib::bgr_pixel>& image, const dlib::rectangle& box) const;

 private:
  struct Cascade {
    std::vector<unsigned long> anchor_index;            // feature pixel -> shape point
    std::vector<dlib::vector<float, 2>> anchor_deltas;  // feature pixel offset from that point
    std::vector<uint32_t> split_first, split_second;    // feature pixel pairs compared at each split
    std::vector<float> split_threshold;
    std::vector<size_t> tree_split_offset;  // first split of tree t; splits of tree t end at t+1's
    std::vector<size_t> tree_leaf_offset;   // first float of tree t's leaves
    std::vector<float> owned_leaves;        // the leaves when read from a dlib file
    const float* leaves = nullptr;          // leaf values, 2 * num_parts floats each
    size_t leaf_floats = 0;
  };

  dlib::matrix<float, 0, 1> initial_shape_;
  std::vector<Cascade> cascades_;
  std::shared_ptr<const MappedFile> mapped_;  // holds the leaves of LoadFlat
};

}  // namespace hemiface
