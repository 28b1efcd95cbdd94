#include "measures/movement.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "framework/geometry/procrustes.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Movements below this fraction of the inter-ocular distance are rounding noise.
constexpr double kStillFraction = 1e-9;

Points Rows(const Points& points, const std::vector<int>& rows) {
  Points out(static_cast<Eigen::Index>(rows.size()), 2);
  for (size_t k = 0; k < rows.size(); ++k) out.row(static_cast<Eigen::Index>(k)) = points.row(rows[k]);
  return out;
}

class MovementImpl final : public Measure {
 public:
  MovementImpl(const MovementOptions& options, const LandmarkScheme& scheme) : options_(options) {
    for (const MirrorPair& p : scheme.pairs) {
      left_.push_back(p.left);
      right_.push_back(p.right);
    }
    if (options.include_midline) {
      left_.insert(left_.end(), scheme.midline.begin(), scheme.midline.end());
      right_.insert(right_.end(), scheme.midline.begin(), scheme.midline.end());
    }
    neutral_left_ = Rows(options.neutral, left_);
    neutral_right_ = Rows(options.neutral, right_);
    neutral_iod_ = (options.neutral.row(scheme.normalisation_a) - options.neutral.row(scheme.normalisation_b)).norm();
    alignment_.allow_scale = options.allow_scale;
  }

  std::vector<std::string> ColumnNames() const override {
    return {"movement_left_px", "movement_right_px", "movement_px", "movement_left",
            "movement_right",   "movement",          "movement_laterality"};
  }

  MeasureResult Compute(const Frame&, const TrackResult& track) override {
    MeasureResult result;
    if (!track.success) {
      result.message = "no landmarks";
      return result;
    }
    Points scaled;
    const Points* points = &track.landmarks.points;
    if (options_.pose_corrected) {
      if (!track.pose || !track.pose->success || track.pose->excluded) {
        result.message = track.pose ? track.pose->message : "no head pose";
        return result;
      }
      scaled = track.pose->frontal * (options_.neutral_px_per_mm / track.pose->px_per_mm);
      points = &scaled;
    }
    const Points* neutral_left = &neutral_left_;
    const Points* neutral_right = &neutral_right_;
    Points turned_left, turned_right;
    if (points == &scaled && track.pose->turn_per_radian.rows() == options_.neutral.rows()) {
      // The turn calibration the frame had, at the neutral's yaw (see MovementOptions).
      const Points turned = options_.neutral - (options_.neutral_yaw * neutral_iod_) * track.pose->turn_per_radian;
      turned_left = Rows(turned, left_);
      turned_right = Rows(turned, right_);
      neutral_left = &turned_left;
      neutral_right = &turned_right;
    }
    // Current half aligned onto the neutral half: residuals are in the neutral face's pixels.
    const double left = AlignProcrustes(Rows(*points, left_), *neutral_left, {}, alignment_).rms;
    const double right = AlignProcrustes(Rows(*points, right_), *neutral_right, {}, alignment_).rms;
    const double overall = 0.5 * (left + right);
    // Without movement (below numerical noise) laterality is undefined, not 0.
    const bool moved = left + right > kStillFraction * neutral_iod_;
    result.values = {left, right, overall, left / neutral_iod_, right / neutral_iod_, overall / neutral_iod_,
                     moved ? (left - right) / (left + right) : kNaN};
    result.valid = true;
    return result;
  }

  nlohmann::json Describe() const override {
    return {{"neutral", options_.neutral_origin},
            {"neutral_iod_px", neutral_iod_},
            {"allow_scale", options_.allow_scale},
            {"include_midline", options_.include_midline},
            {"pose_corrected", options_.pose_corrected},
            {"points_per_half", left_.size()}};
  }

 private:
  MovementOptions options_;
  std::vector<int> left_, right_;
  Points neutral_left_, neutral_right_;
  double neutral_iod_ = 0;
  ProcrustesOptions alignment_;
};

}  // namespace

bool MovementOptions::Check(const LandmarkScheme& scheme, std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = "movement: " + what;
    return false;
  };
  if (neutral.rows() != scheme.num_points)
    return fail("the neutral face has " + std::to_string(neutral.rows()) + " points; the scheme has " +
                std::to_string(scheme.num_points));
  if (!neutral.allFinite()) return fail("the neutral face holds a non-finite coordinate");
  if ((neutral.row(scheme.normalisation_a) - neutral.row(scheme.normalisation_b)).norm() <= 0)
    return fail("the neutral face's normalisation points coincide");
  if (scheme.pairs.size() + (include_midline ? scheme.midline.size() : 0) < 2)
    return fail("fewer than 2 points per half");
  if (pose_corrected && !(neutral_px_per_mm > 0)) return fail("pose_corrected needs the neutral face's scale");
  return true;
}

std::unique_ptr<Measure> CreateMovement(const MovementOptions& options, const LandmarkScheme& scheme) {
  std::string error;
  if (!options.Check(scheme, &error)) throw Error(ErrorKind::kUsage, error);
  return std::make_unique<MovementImpl>(options, scheme);
}

int ChooseNeutralFrame(const std::vector<NeutralCandidate>& candidates) {
  std::vector<int> valid;
  for (size_t i = 0; i < candidates.size(); ++i)
    if (candidates[i].success) valid.push_back(static_cast<int>(i));
  if (valid.empty()) return -1;
  if (valid.size() <= 2) return valid.front();

  // Similarity-align every shape to the first, in units of the first's size.
  ProcrustesOptions similarity;
  similarity.allow_scale = true;
  const Points& anchor = candidates[static_cast<size_t>(valid.front())].points;
  const double unit = RmsSize(anchor);
  std::vector<Points> aligned;
  for (int i : valid) aligned.push_back(AlignProcrustes(candidates[static_cast<size_t>(i)].points, anchor, {}, similarity).aligned / unit);

  const Eigen::Index n = aligned.front().rows();
  Points median(n, 2);
  std::vector<double> values(aligned.size());
  for (Eigen::Index r = 0; r < n; ++r) {
    for (int c = 0; c < 2; ++c) {
      for (size_t k = 0; k < aligned.size(); ++k) values[k] = aligned[k](r, c);
      std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2), values.end());
      median(r, c) = values[values.size() / 2];
    }
  }
  // Change from the previous valid frame; the first frame takes the change to its successor.
  std::vector<double> motion(aligned.size());
  for (size_t k = 1; k < aligned.size(); ++k) motion[k] = (aligned[k] - aligned[k - 1]).norm();
  motion[0] = motion[1];
  std::vector<double> sorted = motion;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const double median_motion = sorted[sorted.size() / 2];

  size_t best = 0;
  double best_distance = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < aligned.size(); ++k) {
    if (motion[k] > median_motion) continue;
    const double distance = (aligned[k] - median).norm();
    if (distance < best_distance) {
      best_distance = distance;
      best = k;
    }
  }
  return valid[best];
}

}  // namespace hemiface
