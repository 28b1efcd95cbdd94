#include "framework/pose/tracker_pose_bias.h"

#include <cmath>
#include <sstream>

#include "framework/util/errors.h"
#include "framework/util/text_lines.h"

namespace hemiface {

// The embedded framework/pose/data/dlib68_pose_bias.txt (generated at build time by cmake/embed_file.cmake).
extern const unsigned char kDlib68PoseBias[];
extern const unsigned long kDlib68PoseBiasSize;

namespace {

[[noreturn]] void Fail(const std::string& name, int line, const std::string& what) {
  throw Error(ErrorKind::kModel, name + ":" + std::to_string(line) + ": " + what);
}

}  // namespace

void TrackerPoseBias::Remove(double yaw, Points* frontal) const {
  const double iod = (frontal->row(normalisation_a) - frontal->row(normalisation_b)).norm();
  *frontal -= (yaw * iod) * per_radian;
}

TrackerPoseBias ReadTrackerPoseBias(std::istream& in, const std::string& name) {
  TrackerPoseBias bias;
  std::string text;
  CommentedLineReader lines(in);
  if (!lines.Next(&text) || text != "hemiface-tracker-bias 1")
    Fail(name, lines.line_number(), "not a hemiface tracker bias file (expected 'hemiface-tracker-bias 1')");
  int points = -1;
  while (points < 0 && lines.Next(&text)) {
    std::istringstream fields(text);
    std::string key;
    fields >> key;
    std::string* value = key == "name" ? &bias.name : key == "tracker" ? &bias.tracker
                         : key == "model_sha256" ? &bias.model_sha256 : key == "scheme" ? &bias.scheme : nullptr;
    if (value) {
      if (!(fields >> *value)) Fail(name, lines.line_number(), key + " needs a value");
    } else if (key == "faces") {
      if (!(fields >> bias.faces) || bias.faces < 1) Fail(name, lines.line_number(), "faces must be a count >= 1");
    } else if (key == "normalisation") {
      if (!(fields >> bias.normalisation_a >> bias.normalisation_b) || bias.normalisation_a < 0 || bias.normalisation_b < 0 ||
          bias.normalisation_a == bias.normalisation_b)
        Fail(name, lines.line_number(), "normalisation needs two distinct point indices");
    } else if (key == "points") {
      if (!(fields >> points) || points < 2 || points > 10000) Fail(name, lines.line_number(), "points must be in [2, 10000]");
    } else {
      Fail(name, lines.line_number(), "unknown key '" + key + "'");
    }
  }
  if (points < 0) Fail(name, lines.line_number(), "no 'points' line");
  if (bias.name.empty() || bias.tracker.empty() || bias.model_sha256.empty() || bias.scheme.empty() || bias.faces == 0 ||
      bias.normalisation_a < 0)
    Fail(name, lines.line_number(), "name, tracker, model_sha256, scheme, normalisation and faces must come before 'points'");
  if (bias.normalisation_a >= points || bias.normalisation_b >= points)
    Fail(name, lines.line_number(), "the normalisation points must be among the " + std::to_string(points) + " points");
  bias.per_radian.resize(points, 2);
  for (int i = 0; i < points; ++i) {
    int index = -1;
    double x = NAN, y = NAN;
    if (!lines.Next(&text)) Fail(name, lines.line_number(), "expected " + std::to_string(points) + " point lines");
    std::istringstream fields(text);
    if (!(fields >> index >> x >> y) || index != i || !std::isfinite(x) || !std::isfinite(y))
      Fail(name, lines.line_number(), "expected '" + std::to_string(i) + " AX AY' with finite numbers");
    bias.per_radian(i, 0) = x;
    bias.per_radian(i, 1) = y;
  }
  if (lines.Next(&text)) Fail(name, lines.line_number(), "unexpected line after the points");
  return bias;
}

const TrackerPoseBias& BuiltinDlib68PoseBias() {
  static const TrackerPoseBias bias = [] {
    std::istringstream in(std::string(reinterpret_cast<const char*>(kDlib68PoseBias), kDlib68PoseBiasSize));
    return ReadTrackerPoseBias(in, "dlib68_pose_bias.txt");
  }();
  return bias;
}

const TrackerPoseBias* BuiltinTrackerPoseBias(const std::string& tracker, const nlohmann::json& settings) {
  const TrackerPoseBias& dlib68 = BuiltinDlib68PoseBias();
  if (tracker == dlib68.tracker && settings.is_object() && settings.contains("model_sha256") &&
      settings["model_sha256"].is_string() && settings["model_sha256"].get<std::string>() == dlib68.model_sha256)
    return &dlib68;
  return nullptr;
}

}  // namespace hemiface
