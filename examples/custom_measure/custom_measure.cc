// A measure of your own beside hemiface's: the height difference of the mouth corners over
// the inter-ocular distance, run by hemiface's whole pipeline (the same code as
// `hemiface measure`: tracker, pose step, the built-in measures, frames.csv, summary.json,
// report).
//
//   custom_measure VIDEO --out DIR [any option of `hemiface measure`]
//
// Without --measure it measures procrustes and mouth_corner_height. frames.csv gets the column
// mouth_corner_height: the subject's right mouth corner (iBUG 68 point 48) minus the left one
// (54), measured perpendicular to the line through the outer eye corners (36, 45) so that a
// rolled head does not count, in units of their distance; > 0 when the subject's left corner
// is higher.

#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/measure_video.h"
#include "framework/core/measure.h"
#include "framework/util/errors.h"
#include "measures/builtin_measures.h"

namespace {

class MouthCornerHeight final : public hemiface::Measure {
 public:
  explicit MouthCornerHeight(const hemiface::LandmarkScheme& scheme) {
    if (scheme.name != "ibug68")
      throw hemiface::Error(hemiface::ErrorKind::kUsage,
                            "measure mouth_corner_height needs the ibug68 scheme, not '" + scheme.name + "'");
  }

  std::vector<std::string> ColumnNames() const override { return {"mouth_corner_height"}; }

  hemiface::MeasureResult Compute(const hemiface::Frame&, const hemiface::TrackResult& track) override {
    hemiface::MeasureResult result;
    if (!track.success) {
      result.message = "no landmarks";
      return result;
    }
    const auto& p = track.landmarks.points;
    const auto& visible = track.landmarks.visible;
    for (int i : {kRightEye, kLeftEye, kRightCorner, kLeftCorner}) {
      if (static_cast<size_t>(i) < visible.size() && !visible[static_cast<size_t>(i)]) {
        result.message = "point " + std::to_string(i) + " not visible";
        return result;
      }
    }
    const Eigen::RowVector2d eye_line = p.row(kLeftEye) - p.row(kRightEye);
    const double iod = eye_line.norm();
    if (!(iod > 0)) {
      result.message = "the outer eye corners coincide";
      return result;
    }
    // The image's "down" turned with the eye line: (-sin, cos) of its angle. y grows downwards,
    // so the right corner's coordinate minus the left's is > 0 when the left corner is higher.
    const Eigen::RowVector2d down(-eye_line.y() / iod, eye_line.x() / iod);
    const double difference = (p.row(kRightCorner) - p.row(kLeftCorner)).dot(down);
    result.values = {difference / iod};
    result.valid = true;
    return result;
  }

  nlohmann::json Describe() const override {
    return {{"points", {{"right_corner", kRightCorner}, {"left_corner", kLeftCorner}}},
            {"normalisation", {kRightEye, kLeftEye}},
            {"sign", "> 0 when the subject's left mouth corner is higher"}};
  }

 private:
  // iBUG 68, 0-based; right and left are the subject's.
  static constexpr int kRightEye = 36, kLeftEye = 45, kRightCorner = 48, kLeftCorner = 54;
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  bool has_measure = false;
  for (const std::string& a : args) has_measure |= a == "--measure" || a == "-m" || a.rfind("--measure=", 0) == 0;
  if (!has_measure) args.insert(args.end(), {"--measure", "procrustes,mouth_corner_height"});

  hemiface::cli::MeasureVideoContext context;
  context.register_measures = [](hemiface::MeasureRegistry* registry) {
    registry->Add("mouth_corner_height", "height difference of the mouth corners over the inter-ocular distance",
                  [](const hemiface::MeasureConfig& config) { return std::make_unique<MouthCornerHeight>(config.scheme); });
  };
  try {
    return hemiface::cli::MeasureVideo(args, context);
  } catch (const hemiface::Error& e) {
    std::cerr << "custom_measure: " << e.what() << "\n";
    return hemiface::ExitCode(e.kind());
  }
}
