#include "framework/phantom/phantom_script.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "framework/util/csv.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Segment boundaries are sums of decimal durations, so t = k / fps lands on a boundary only
// up to rounding; this tolerance puts such a frame into the segment that starts there.
constexpr double kTimeTolerance = 1e-9;
constexpr double kMaxPhantomFrames = 1e8;
constexpr double kMaxTurnDeg = 60;  // beyond it the face mesh would show its edges

const std::map<std::string, PhantomExpression>& Expressions() {
  static const std::map<std::string, PhantomExpression> expressions = {
      {"brow", PhantomExpression::kBrow},         {"eye_close", PhantomExpression::kEyeClose},
      {"neutral", PhantomExpression::kNeutral},   {"pan", PhantomExpression::kPan},
      {"mouth_pull", PhantomExpression::kMouthPull}, {"smile", PhantomExpression::kSmile},
      {"turn", PhantomExpression::kTurn},         {"blend", PhantomExpression::kBlend}};
  return expressions;
}

std::string Join(const std::vector<std::string>& names) {
  std::string joined;
  for (const std::string& n : names) joined += (joined.empty() ? "" : ", ") + n;
  return joined;
}

// The keys each expression takes.
std::vector<std::string> KeysOf(PhantomExpression expression) {
  switch (expression) {
    case PhantomExpression::kNeutral: return {};
    case PhantomExpression::kPan: return {"dx", "dy"};
    case PhantomExpression::kTurn: return {"pitch", "roll", "yaw"};
    case PhantomExpression::kBlend: return {};  // blendshape names, checked by the 3-D renderer
    default: return {"amount", "side"};
  }
}

std::vector<std::string> Tokens(const std::string& line) {
  std::istringstream stream(line.substr(0, line.find('#')));
  std::vector<std::string> tokens;
  std::string token;
  while (stream >> token) tokens.push_back(token);
  return tokens;
}

// True when `text` as a whole is a decimal number (finite or not), so "-1" and "inf" get a
// range message rather than a syntax one.
bool LooksNumeric(const std::string& text) {
  char* end = nullptr;
  std::strtod(text.c_str(), &end);
  return !text.empty() && end == text.c_str() + text.size();
}

enum class Bound { kAny, kNonNegative, kPositive };

class LineParser {
 public:
  LineParser(const std::string& source_name, int line) : prefix_("'" + source_name + "' line " + std::to_string(line) + ": ") {}

  [[noreturn]] void Fail(const std::string& what) const { throw Error(ErrorKind::kData, prefix_ + what); }

  double Number(const std::string& name, const std::string& text, Bound bound) const {
    double value = 0;
    const bool finite = ParseFiniteDouble(text, &value);
    switch (bound) {
      case Bound::kAny:
        if (!finite) Fail(name + " must be a finite number, got '" + text + "'");
        break;
      case Bound::kNonNegative:
        if (!finite || value < 0) Fail(name + " must be a finite number >= 0, got '" + text + "'");
        break;
      case Bound::kPositive:
        if (!finite || value <= 0) Fail(name + " must be a finite number > 0, got '" + text + "'");
        break;
    }
    return value;
  }

 private:
  std::string prefix_;
};

PhantomSegment ParseSegment(const std::vector<std::string>& tokens, const LineParser& parser) {
  PhantomSegment segment;
  segment.duration_s = parser.Number("SECONDS", tokens[0], Bound::kPositive);
  if (tokens.size() < 2) parser.Fail("segment of " + tokens[0] + " s has no EXPRESSION");
  const auto found = Expressions().find(tokens[1]);
  if (found == Expressions().end()) {
    std::vector<std::string> known;
    for (const auto& entry : Expressions()) known.push_back(entry.first);
    parser.Fail("unknown expression '" + tokens[1] + "'; known: " + Join(known));
  }
  segment.expression = found->second;
  const std::vector<std::string> allowed = KeysOf(segment.expression);
  std::vector<std::string> seen;
  for (size_t i = 2; i < tokens.size(); ++i) {
    const std::string& token = tokens[i];
    const size_t eq = token.find('=');
    if (eq == std::string::npos || eq == 0) parser.Fail("expected KEY=VALUE, got '" + token + "'");
    const std::string key = token.substr(0, eq), value = token.substr(eq + 1);
    if (segment.expression == PhantomExpression::kBlend) {
      for (const auto& [name, unused] : segment.blend)
        if (name == key) parser.Fail("blendshape '" + key + "' given twice");
      const double weight = parser.Number(key, value, Bound::kNonNegative);
      if (weight > 1) parser.Fail("blendshape weight " + key + " must be in [0, 1], got '" + value + "'");
      segment.blend.emplace_back(key, weight);
      continue;
    }
    if (key != "side" && key != "amount" && key != "dx" && key != "dy" && key != "yaw" && key != "pitch" && key != "roll")
      parser.Fail("unknown key '" + key + "'; known: amount, dx, dy, pitch, roll, side, yaw");
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      parser.Fail("key '" + key + "' does not apply to " + tokens[1] + " (" + tokens[1] + " takes " +
                  (allowed.empty() ? std::string("no keys") : Join(allowed)) + ")");
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) parser.Fail("key '" + key + "' given twice");
    seen.push_back(key);
    if (key == "side") {
      if (value == "left") segment.side = PhantomSide::kLeft;
      else if (value == "right") segment.side = PhantomSide::kRight;
      else if (value == "both") segment.side = PhantomSide::kBoth;
      else parser.Fail("side must be left, right or both, got '" + value + "'");
    } else if (key == "amount") {
      segment.amount = parser.Number("amount", value, Bound::kNonNegative);
      // At 1 the lid has moved the model's fullest way towards the lower lid; much beyond it
      // would pass the lower lid, whatever the face.
      if (segment.expression == PhantomExpression::kEyeClose && segment.amount > 1)
        parser.Fail("eye_close amount must be <= 1 (the model's fullest closure), got '" + value + "'");
    } else if (key == "dx" || key == "dy") {
      (key == "dx" ? segment.dx : segment.dy) = parser.Number(key, value, Bound::kAny);
    } else {
      const int axis = key == "pitch" ? 0 : key == "yaw" ? 1 : 2;
      segment.turn_deg(axis) = parser.Number(key, value, Bound::kAny);
      if (std::abs(segment.turn_deg(axis)) > kMaxTurnDeg)
        parser.Fail(key + " must be within +-" + std::to_string(static_cast<int>(kMaxTurnDeg)) + " degrees, got '" + value + "'");
      segment.turn_given[static_cast<size_t>(axis)] = true;
    }
  }
  if (segment.expression == PhantomExpression::kBlend && segment.blend.empty())
    parser.Fail("blend needs at least one NAME=W");
  if (segment.expression == PhantomExpression::kTurn && seen.empty()) parser.Fail("turn needs yaw=, pitch= or roll=");
  return segment;
}

}  // namespace

const char* ToString(PhantomExpression expression) {
  switch (expression) {
    case PhantomExpression::kNeutral: return "neutral";
    case PhantomExpression::kSmile: return "smile";
    case PhantomExpression::kBrow: return "brow";
    case PhantomExpression::kEyeClose: return "eye_close";
    case PhantomExpression::kMouthPull: return "mouth_pull";
    case PhantomExpression::kPan: return "pan";
    case PhantomExpression::kTurn: return "turn";
    case PhantomExpression::kBlend: return "blend";
  }
  return "?";
}

const char* ToString(PhantomSide side) {
  switch (side) {
    case PhantomSide::kLeft: return "left";
    case PhantomSide::kRight: return "right";
    case PhantomSide::kBoth: return "both";
  }
  return "?";
}

const char* const kDefaultPhantomScript =
    "# hemiface phantom default script: each expression alone, then a pan.\n"
    "fps 25\n"
    "# SECONDS EXPRESSION [side=left|right|both] [amount=A] [dx=PX] [dy=PX]\n"
    "1.0 neutral\n"
    "2.0 smile side=both amount=1\n"
    "2.0 smile side=left amount=1\n"
    "2.0 smile side=right amount=1\n"
    "2.0 brow side=left amount=1\n"
    "2.0 eye_close side=right amount=1\n"
    "3.0 pan dx=60 dy=0\n";

const char* const kDefault3dPhantomScript =
    "# hemiface phantom default 3-D script: the head turns; one-sided expressions at 0 and 20 deg of yaw.\n"
    "fps 25\n"
    "# SECONDS turn [yaw=DEG] [pitch=DEG] [roll=DEG]   (pose_Ry, pose_Rx, pose_Rz; kept after the segment)\n"
    "1.0 neutral\n"
    "2.0 turn yaw=30\n"
    "2.0 turn yaw=-30\n"
    "2.0 turn yaw=0\n"
    "1.5 turn pitch=15\n"
    "1.5 turn pitch=-15\n"
    "1.0 turn pitch=0\n"
    "2.0 smile side=left amount=1\n"
    "2.0 brow side=right amount=1\n"
    "1.0 turn yaw=20\n"
    "2.0 smile side=left amount=1\n"
    "2.0 brow side=right amount=1\n"
    "1.0 turn yaw=-20\n"
    "2.0 eye_close side=left amount=1\n"
    "1.0 turn yaw=0\n";

double PhantomScript::DurationSeconds() const {
  double total = 0;
  for (const PhantomSegment& s : segments) total += s.duration_s;
  return total;
}

bool PhantomScript::Is3d() const {
  for (const PhantomSegment& s : segments)
    if (s.expression == PhantomExpression::kTurn || s.expression == PhantomExpression::kBlend) return true;
  return false;
}

int64_t PhantomScript::FrameCount() const {
  return static_cast<int64_t>(std::ceil(DurationSeconds() * fps - kTimeTolerance * fps));
}

PhantomScript ParsePhantomScript(const std::string& text, const std::string& source_name) {
  PhantomScript script;
  int fps_line = 0;
  std::istringstream in(text);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::vector<std::string> tokens = Tokens(line);
    if (tokens.empty()) continue;
    const LineParser parser(source_name, number);
    if (tokens[0] == "fps") {
      if (fps_line > 0) parser.Fail("fps given twice (first on line " + std::to_string(fps_line) + ")");
      if (tokens.size() < 2) parser.Fail("fps needs a value");
      if (tokens.size() > 2) parser.Fail("fps takes one value, got " + std::to_string(tokens.size() - 1));
      script.fps = parser.Number("fps", tokens[1], Bound::kPositive);
      fps_line = number;
    } else if (LooksNumeric(tokens[0])) {
      script.segments.push_back(ParseSegment(tokens, parser));
      script.segments.back().line = number;
    } else {
      parser.Fail("expected 'fps N' or 'SECONDS EXPRESSION [KEY=VALUE ...]', got '" + tokens[0] + "'");
    }
  }
  if (script.segments.empty())
    throw Error(ErrorKind::kData, "'" + source_name + "': no segments, so the total duration is 0 s");
  // FrameCount casts to int64, undefined beyond its range; no phantom needs this many frames.
  if (!(script.DurationSeconds() * script.fps <= kMaxPhantomFrames)) {
    std::ostringstream what;
    what << "'" << source_name << "': the total duration " << script.DurationSeconds() << " s at " << script.fps
         << " fps is more than " << kMaxPhantomFrames << " frames";
    throw Error(ErrorKind::kData, what.str());
  }
  if (script.FrameCount() < 1) {
    std::ostringstream what;
    what << "'" << source_name << "': the total duration " << script.DurationSeconds() << " s at " << script.fps
         << " fps is shorter than one frame";
    throw Error(ErrorKind::kData, what.str());
  }
  return script;
}

PhantomScript ReadPhantomScript(const std::string& path, std::string* text) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorKind::kInput, "cannot read script '" + path + "'");
  std::ostringstream contents;
  contents << in.rdbuf();
  if (in.bad()) throw Error(ErrorKind::kInput, "cannot read script '" + path + "'");
  if (text) *text = contents.str();
  return ParsePhantomScript(contents.str(), path);
}

PhantomState PhantomStateAt(const PhantomScript& script, int64_t frame) {
  assert(frame >= 0 && frame < script.FrameCount());
  PhantomState state;
  state.frame = frame;
  state.timestamp_s = static_cast<double>(frame) / script.fps;
  double start = 0;
  for (size_t i = 0; i < script.segments.size(); ++i) {
    const PhantomSegment& s = script.segments[i];
    const double end = start + s.duration_s;
    const bool last = i + 1 == script.segments.size();
    if (state.timestamp_s < end - kTimeTolerance || last) {
      const double progress = std::clamp((state.timestamp_s - start) / s.duration_s, 0.0, 1.0);
      state.segment = static_cast<int>(i);
      state.expression = s.expression;
      state.side = s.side;
      const double ramp = std::sin(kPi * progress);
      if (s.expression == PhantomExpression::kPan) {
        state.pan += progress * Eigen::Vector2d(s.dx, s.dy);
      } else if (s.expression == PhantomExpression::kTurn) {
        for (int axis = 0; axis < 3; ++axis)
          if (s.turn_given[static_cast<size_t>(axis)])
            state.euler_deg(axis) += progress * (s.turn_deg(axis) - state.euler_deg(axis));
      } else if (s.expression == PhantomExpression::kBlend) {
        for (const auto& [name, weight] : s.blend) state.blend.emplace_back(name, weight * ramp * ramp);
      } else if (s.expression != PhantomExpression::kNeutral) {
        const double amount = s.amount * ramp * ramp;
        if (s.side != PhantomSide::kRight) state.amount_left = amount;
        if (s.side != PhantomSide::kLeft) state.amount_right = amount;
      }
      return state;
    }
    if (s.expression == PhantomExpression::kPan) state.pan += Eigen::Vector2d(s.dx, s.dy);
    if (s.expression == PhantomExpression::kTurn)
      for (int axis = 0; axis < 3; ++axis)
        if (s.turn_given[static_cast<size_t>(axis)]) state.euler_deg(axis) = s.turn_deg(axis);
    start = end;
  }
  return state;
}

}  // namespace hemiface
