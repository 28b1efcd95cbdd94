// framework/phantom/phantom_script.h: the script format, its errors, and what it shows at each frame.

#include "framework/phantom/phantom_script.h"

#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <utility>

#include "framework/util/errors.h"
#include "tests/support/test_support.h"

using namespace hemiface;

namespace {

// The error a script raises, or "" if it parses.
std::pair<ErrorKind, std::string> ParseError(const std::string& text) {
  try {
    ParsePhantomScript(text, "s.txt");
  } catch (const Error& e) {
    return {e.kind(), e.what()};
  }
  return {ErrorKind::kUsage, ""};
}

}  // namespace

TEST_CASE("the default script parses: fps, seven segments, 14 s = 350 frames") {
  const PhantomScript s = ParsePhantomScript(kDefaultPhantomScript, "default");
  CHECK(s.fps == 25);
  REQUIRE(s.segments.size() == 7);
  CHECK(s.DurationSeconds() == doctest::Approx(14.0));
  CHECK(s.FrameCount() == 350);
  CHECK(s.segments[0].expression == PhantomExpression::kNeutral);
  CHECK(s.segments[1].expression == PhantomExpression::kSmile);
  CHECK(s.segments[1].side == PhantomSide::kBoth);
  CHECK(s.segments[2].side == PhantomSide::kLeft);
  CHECK(s.segments[3].side == PhantomSide::kRight);
  CHECK(s.segments[4].expression == PhantomExpression::kBrow);
  CHECK(s.segments[5].expression == PhantomExpression::kEyeClose);
  CHECK(s.segments[6].expression == PhantomExpression::kPan);
  CHECK(s.segments[6].dx == 60);
  CHECK(s.segments[6].dy == 0);
  CHECK(s.segments[6].duration_s == 3.0);
  CHECK(s.segments[0].line == 4);  // after a comment, fps and another comment
}

TEST_CASE("script syntax: defaults, trailing comments, tabs, blank lines, negative pans") {
  const PhantomScript s = ParsePhantomScript("\n  # a comment\n0.5\tsmile   # trailing\n\n2 pan dx=-3.5\n1 brow amount=0.25 side=right\n",
                                             "s.txt");
  CHECK(s.fps == 25);
  REQUIRE(s.segments.size() == 3);
  CHECK(s.segments[0].side == PhantomSide::kBoth);
  CHECK(s.segments[0].amount == 1);
  CHECK(s.segments[0].line == 3);
  CHECK(s.segments[1].dx == -3.5);
  CHECK(s.segments[1].dy == 0);
  CHECK(s.segments[2].amount == 0.25);
  CHECK(s.segments[2].side == PhantomSide::kRight);
  CHECK(s.FrameCount() == 88);  // 3.5 s at 25 fps: t = 0 .. 3.48
  CHECK(ParsePhantomScript("fps 10\n0.25 neutral\n", "s.txt").FrameCount() == 3);  // t = 0, 0.1, 0.2
}

TEST_CASE("script errors name the file and line and are data errors") {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"fps 25\n1 frown\n", "'s.txt' line 2: unknown expression 'frown'; known: blend, brow, eye_close, mouth_pull, neutral, pan, smile, turn"},
      {"1 smile side=up", "'s.txt' line 1: side must be left, right or both, got 'up'"},
      {"1 smile amount=-1", "'s.txt' line 1: amount must be a finite number >= 0, got '-1'"},
      {"1 smile amount=nan", "'s.txt' line 1: amount must be a finite number >= 0, got 'nan'"},
      {"1 smile amount=2x", "'s.txt' line 1: amount must be a finite number >= 0, got '2x'"},
      {"#\n-1 neutral", "'s.txt' line 2: SECONDS must be a finite number > 0, got '-1'"},
      {"inf neutral", "'s.txt' line 1: SECONDS must be a finite number > 0, got 'inf'"},
      {"0 neutral", "'s.txt' line 1: SECONDS must be a finite number > 0, got '0'"},
      {"1 pan dx=inf", "'s.txt' line 1: dx must be a finite number, got 'inf'"},
      {"1 smile speed=2", "'s.txt' line 1: unknown key 'speed'; known: amount, dx, dy, pitch, roll, side, yaw"},
      {"1 smile dx=3", "'s.txt' line 1: key 'dx' does not apply to smile (smile takes amount, side)"},
      {"1 pan side=left", "'s.txt' line 1: key 'side' does not apply to pan (pan takes dx, dy)"},
      {"1 neutral amount=1", "'s.txt' line 1: key 'amount' does not apply to neutral (neutral takes no keys)"},
      {"1 smile amount=1 amount=2", "'s.txt' line 1: key 'amount' given twice"},
      {"1 smile amount", "'s.txt' line 1: expected KEY=VALUE, got 'amount'"},
      {"1 smile =1", "'s.txt' line 1: expected KEY=VALUE, got '=1'"},
      {"1 eye_close amount=1.5", "'s.txt' line 1: eye_close amount must be <= 1 (the model's fullest closure), got '1.5'"},
      {"smile 1", "'s.txt' line 1: expected 'fps N' or 'SECONDS EXPRESSION [KEY=VALUE ...]', got 'smile'"},
      {"2", "'s.txt' line 1: segment of 2 s has no EXPRESSION"},
      {"\nfps\n1 neutral", "'s.txt' line 2: fps needs a value"},
      {"fps 0", "'s.txt' line 1: fps must be a finite number > 0, got '0'"},
      {"fps 25 30", "'s.txt' line 1: fps takes one value, got 2"},
      {"fps 25\n1 neutral\nfps 30", "'s.txt' line 3: fps given twice (first on line 1)"},
      {"# nothing\n\nfps 25\n", "'s.txt': no segments, so the total duration is 0 s"},
      {"", "'s.txt': no segments, so the total duration is 0 s"},
      {"1e-12 neutral", "'s.txt': the total duration 1e-12 s at 25 fps is shorter than one frame"},
      // Found by fuzz/phantom_script_fuzz: the frame count's cast to int64 was undefined.
      {"fps 1e200\n1e200 neutral", "'s.txt': the total duration 1e+200 s at 1e+200 fps is more than 1e+08 frames"},
  };
  for (const auto& [text, message] : cases) {
    CAPTURE(text);
    const auto [kind, what] = ParseError(text);
    CHECK(what == message);
    CHECK(kind == ErrorKind::kData);
  }
}

TEST_CASE("an unreadable script file is an input error; a file is parsed with its path in messages") {
  CHECK_THROWS_WITH_AS(ReadPhantomScript("/nonexistent/script.txt"), "cannot read script '/nonexistent/script.txt'", Error);
  try {
    ReadPhantomScript("/nonexistent/script.txt");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::kInput);
  }
  const std::string path = testing::FreshDir("phantom_script") + "/bad.txt";
  std::ofstream(path) << "fps 25\n\n1 smile side=middle\n";
  CHECK_THROWS_WITH_AS(ReadPhantomScript(path), ("'" + path + "' line 3: side must be left, right or both, got 'middle'").c_str(),
                       Error);
  std::ofstream(path) << "2 smile\n";
  std::string text;
  CHECK(ReadPhantomScript(path, &text).FrameCount() == 50);
  CHECK(text == "2 smile\n");
}

TEST_CASE("expression amounts ramp 0 -> A -> 0 as sin^2 within a segment, on the chosen side only") {
  const PhantomScript s = ParsePhantomScript("1 neutral\n2 smile side=left amount=0.8\n2 brow side=both amount=0.5\n", "s.txt");
  REQUIRE(s.FrameCount() == 125);
  CHECK(PhantomStateAt(s, 24).amount_left == 0);
  const PhantomState start = PhantomStateAt(s, 25);
  CHECK(start.segment == 1);
  CHECK(start.expression == PhantomExpression::kSmile);
  CHECK(start.side == PhantomSide::kLeft);
  CHECK(start.amount_left == doctest::Approx(0).epsilon(1e-12));
  CHECK(PhantomStateAt(s, 50).amount_left == doctest::Approx(0.8));  // the middle of the segment
  const double t = 0.6 / 2.0;                                        // frame 40: 0.6 s into 2 s
  CHECK(PhantomStateAt(s, 40).amount_left == doctest::Approx(0.8 * std::sin(M_PI * t) * std::sin(M_PI * t)));
  for (int64_t k = 25; k < 75; ++k) {
    CAPTURE(k);
    const PhantomState now = PhantomStateAt(s, k), next = PhantomStateAt(s, k + 1);
    CHECK(now.amount_right == 0);
    CHECK(now.timestamp_s == doctest::Approx(k / 25.0));
    if (k < 50) CHECK(next.amount_left > now.amount_left);
    if (k >= 50 && k < 74) CHECK(next.amount_left < now.amount_left);
  }
  CHECK(PhantomStateAt(s, 74).amount_left < 0.01);
  const PhantomState brow = PhantomStateAt(s, 100);
  CHECK(brow.segment == 2);
  CHECK(brow.amount_left == doctest::Approx(0.5));
  CHECK(brow.amount_right == doctest::Approx(0.5));
}

TEST_CASE("a pan moves linearly over its segment and the offset persists") {
  const PhantomScript s = ParsePhantomScript("fps 10\n1 pan dx=10 dy=-4\n1 smile\n1 pan dx=-5\n", "s.txt");
  REQUIRE(s.FrameCount() == 30);
  CHECK(PhantomStateAt(s, 0).pan.isZero());
  CHECK(PhantomStateAt(s, 5).pan.isApprox(Eigen::Vector2d(5, -2)));
  for (int k : {10, 15, 19}) CHECK(PhantomStateAt(s, k).pan.isApprox(Eigen::Vector2d(10, -4)));
  CHECK(PhantomStateAt(s, 15).amount_left > 0);  // an expression on top of the offset
  CHECK(PhantomStateAt(s, 25).pan.isApprox(Eigen::Vector2d(7.5, -4)));
  CHECK(PhantomStateAt(s, 25).amount_left == 0);
}


TEST_CASE("3-D directives: a turn is interpolated and kept, a blend rises and falls; both make the script 3-D") {
  const PhantomScript s = ParsePhantomScript(
      "fps 10\n1 neutral\n2 turn yaw=30 pitch=-10\n1 blend mouthSmile_L=0.8 browDown_R=0.5\n1 turn roll=5\n", "s.txt");
  CHECK(s.Is3d());
  CHECK_FALSE(ParsePhantomScript("1 smile\n1 pan dx=3\n", "s.txt").Is3d());
  CHECK(PhantomStateAt(s, 5).euler_deg.isZero());
  const PhantomState mid_turn = PhantomStateAt(s, 20);  // t = 2: halfway through the turn
  CHECK(mid_turn.expression == PhantomExpression::kTurn);
  CHECK(mid_turn.euler_deg.y() == doctest::Approx(15));
  CHECK(mid_turn.euler_deg.x() == doctest::Approx(-5));
  const PhantomState blend = PhantomStateAt(s, 35);  // t = 3.5: the blend's peak, the turn kept
  CHECK(blend.euler_deg.y() == doctest::Approx(30));
  REQUIRE(blend.blend.size() == 2);
  CHECK(blend.blend[0].first == "mouthSmile_L");
  CHECK(blend.blend[0].second == doctest::Approx(0.8));
  CHECK(PhantomStateAt(s, 30).blend[1].second == doctest::Approx(0));
  const PhantomState roll = PhantomStateAt(s, 49);
  CHECK(roll.euler_deg.z() == doctest::Approx(5 * 0.9));
  CHECK(roll.euler_deg.y() == doctest::Approx(30));
  CHECK(roll.blend.empty());
  for (const auto& [text, message] : std::vector<std::pair<std::string, std::string>>{
           {"1 turn pitch=61", "'s.txt' line 1: pitch must be within +-60 degrees, got '61'"},
           {"1 turn yaw=10 yaw=20", "'s.txt' line 1: key 'yaw' given twice"},
           {"1 turn side=left", "'s.txt' line 1: key 'side' does not apply to turn (turn takes pitch, roll, yaw)"},
           {"1 blend", "'s.txt' line 1: blend needs at least one NAME=W"},
           {"1 blend jawOpen=0.2 jawOpen=0.3", "'s.txt' line 1: blendshape 'jawOpen' given twice"},
           {"1 blend jawOpen=-1", "'s.txt' line 1: jawOpen must be a finite number >= 0, got '-1'"}}) {
    CAPTURE(text);
    CHECK_THROWS_WITH_AS(ParsePhantomScript(text, "s.txt"), message.c_str(), Error);
  }
}
