#pragma once
// The script of a validation phantom (a video of a face with expressions whose asymmetry is
// known because it is injected): its format, shared by the 2-D warp (framework/phantom/phantom_2d.h)
// and the 3-D head (framework/phantom/phantom_3d.h), and what it shows at each frame.
//
// Script format (one directive per line; '#' starts a comment to the end of the line, blank
// lines are ignored; tokens are separated by spaces or tabs):
//
//   fps N                                   frames per second (optional, default 25, once)
//   SECONDS EXPRESSION [KEY=VALUE ...]      one segment; segments play one after another
//
// EXPRESSION and its keys:
//   neutral                                  the neutral face (no keys)
//   smile     [side=left|right|both] [amount=A]   mouth corners out and up
//   brow      [side=left|right|both] [amount=A]   brow raise
//   eye_close [side=left|right|both] [amount=A]   upper lid towards the lower lid (A <= 1)
//   mouth_pull [side=left|right|both] [amount=A]  that half of the mouth stretched sideways
//                                            (a one-sided grimace; the corner moves the most)
//   pan       [dx=PX] [dy=PX]                whole image moves by (dx, dy) px over the segment
//   turn      [yaw=DEG] [pitch=DEG] [roll=DEG]   3-D only: the head turns to these angles over
//                                            the segment (those not given stay) and keeps them
//   blend     NAME=W [NAME=W ...]            3-D only: the 3-D model's blendshapes by name
//                                            (mouthSmile_L, browDown_R, ...), W in [0, 1]
// side defaults to both, amount to 1, dx and dy to 0. A script with turn or blend is a 3-D
// script (phantom_3d.h); the angles are the pose's (HeadPose: yaw = pose_Ry > 0 when the
// subject turns to their own right, pitch = pose_Rx > 0 looking down, roll = pose_Rz > 0
// toward their own left shoulder), relative to the camera ray, each within +-60 degrees. Sides are the SUBJECT's: the subject's
// left is the image's right in an unmirrored image. SECONDS > 0, fps > 0 and amount >= 0 must
// be finite numbers; dx and dy are finite and may be negative.
//
// Timing: frame k shows time t = k / fps; the video has every frame with t < total duration.
// Within a segment of length T that started at t0, an expression's amount (and a blend's
// weights) is A * sin^2(pi (t - t0) / T): it rises from 0 to A and returns to 0, so
// expressions come and go smoothly and segments join without jumps. A pan moves linearly
// from the offset reached so far to that offset + (dx, dy), and the offset persists into the
// following segments; a turn moves linearly from the angles reached so far to its own, which
// persist likewise.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace hemiface {

enum class PhantomExpression { kNeutral, kSmile, kBrow, kEyeClose, kMouthPull, kPan, kTurn, kBlend };
enum class PhantomSide { kLeft, kRight, kBoth };

const char* ToString(PhantomExpression expression);  // "neutral", "smile", "brow", "eye_close", "pan", ...
const char* ToString(PhantomSide side);              // "left", "right", "both"

struct PhantomSegment {
  double duration_s = 0;
  PhantomExpression expression = PhantomExpression::kNeutral;
  PhantomSide side = PhantomSide::kBoth;
  double amount = 1;          // peak amount of smile, brow, eye_close
  double dx = 0, dy = 0;      // pan, pixels over the segment
  // turn: the angles (degrees; x pitch, y yaw, z roll) where turn_given, else unchanged
  Eigen::Vector3d turn_deg = Eigen::Vector3d::Zero();
  std::array<bool, 3> turn_given = {false, false, false};
  std::vector<std::pair<std::string, double>> blend;  // blend: NAME, peak weight
  int line = 0;               // 1-based line of the script it came from
};

struct PhantomScript {
  double fps = 25;
  std::vector<PhantomSegment> segments;

  double DurationSeconds() const;
  // Whether it needs the 3-D renderer: it has a turn or a blend.
  bool Is3d() const;
  // Frames with t = k / fps < DurationSeconds().
  int64_t FrameCount() const;
};

// The script `hemiface phantom` plays without --script: 14 s, each expression alone on each
// side after a symmetric smile, then a pan.
extern const char* const kDefaultPhantomScript;
// The 3-D script (`hemiface phantom --render 3d`): the neutral head turns to +-30 deg of yaw
// and +-15 of pitch; a one-sided smile and brow raise at 0 and at 20 deg of yaw; an eye
// closes at -20 deg. 24 s.
extern const char* const kDefault3dPhantomScript;

// Parses script text; `source_name` names it in messages. Throws Error(kData)
// "'FILE' line N: ..." for an unknown expression, key or side, a malformed or out-of-range
// number, a key the expression does not take, a missing or repeated fps, and
// "'FILE': ..." for a script without segments, shorter than one frame or longer than 10^8
// frames.
PhantomScript ParsePhantomScript(const std::string& text, const std::string& source_name);

// Reads and parses a script file. Throws Error(kInput) if unreadable, else as above.
PhantomScript ReadPhantomScript(const std::string& path, std::string* text = nullptr);

// What the script shows at one frame.
struct PhantomState {
  int64_t frame = 0;
  double timestamp_s = 0;
  int segment = 0;  // 0-based index into script.segments
  PhantomExpression expression = PhantomExpression::kNeutral;
  PhantomSide side = PhantomSide::kBoth;
  double amount_left = 0;   // current amount of the expression on the subject's left side
  double amount_right = 0;  // ... and right side
  Eigen::Vector2d pan = Eigen::Vector2d::Zero();  // offset of the whole image, pixels
  Eigen::Vector3d euler_deg = Eigen::Vector3d::Zero();  // the head's pitch, yaw, roll (3-D)
  std::vector<std::pair<std::string, double>> blend;  // blendshape weights now (3-D)
};

// requires: 0 <= frame < script.FrameCount().
PhantomState PhantomStateAt(const PhantomScript& script, int64_t frame);

}  // namespace hemiface
