#pragma once
// Measure: numbers per frame computed from a frame's landmarks (and, for texture measures,
// its image). A measure never calls a tracker.

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "framework/core/frame.h"
#include "framework/core/tracker.h"
#include "framework/geometry/landmark_scheme.h"

namespace hemiface {

struct MeasureResult {
  bool valid = false;          // false when the frame gives no value (e.g. tracking failed)
  std::vector<double> values;  // one per ColumnNames() entry when valid
  std::string message;         // why not valid
};

class Measure {
 public:
  Measure() = default;
  Measure(const Measure&) = delete;
  Measure& operator=(const Measure&) = delete;
  virtual ~Measure() = default;

  // Column names for frames.csv, fixed after construction (e.g. "procrustes_asym_px").
  virtual std::vector<std::string> ColumnNames() const = 0;

  // Computes this frame's values from the tracker's result.
  // requires: track.success implies track.landmarks.size() == the scheme's num_points.
  // ensures: valid == false whenever track.success == false; values are finite when valid.
  // Thread safety: not thread safe; one instance per pipeline.
  // A frame's values depend on that frame alone (and on the options), never on earlier
  // frames: a resumed run (measure --resume) restores the tracker's and the pose step's state
  // from its checkpoint, not a measure's. Every built-in measure is so.
  virtual MeasureResult Compute(const Frame& frame, const TrackResult& track) = 0;

  // Options with defaults, for summary.json.
  virtual nlohmann::json Describe() const = 0;
};

}  // namespace hemiface
