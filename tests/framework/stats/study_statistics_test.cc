#include "framework/stats/study_statistics.h"

#include <doctest/doctest.h>

#include <cmath>
#include <functional>

#include "framework/util/errors.h"

using namespace hemiface;

// Expected t and p: mpmath 1.3.0 at 30 digits,
//   m = mean(v); sd = sqrt(sum((x - m)^2) / (n - 1)); t = m / (sd / sqrt(n))
//   p = betainc((n - 1) / 2, 1/2, 0, (n - 1) / (n - 1 + t^2), regularized=True)
namespace {

bool Near(double value, double expected, double relative) {
  return std::fabs(value - expected) <= relative * std::fabs(expected);
}

std::string MessageOf(const std::function<void()>& run, ErrorKind kind = ErrorKind::kData) {
  try {
    run();
  } catch (const Error& e) {
    CHECK(e.kind() == kind);
    return e.what();
  }
  return "(no error)";
}

const std::vector<SubjectSeries> kSubjects = {
    {"A", {1, 2, 3, 4}},                     // mean 2.5, t 3.873, p 0.0305: left
    {"B", {-0.5, -1.5, -1.0, -2.0, -1.0}},   // mean -1.2, t -4.707, p 0.00926: right
    {"C", {0.3, -0.2, 0.1, -0.4}},           // mean -0.05, p 0.769: none
    {"D", {2, 2, 2}},                        // no variation, mean 2: t = inf, p = 0, left
    {"E", {0.5, 0.7}},                       // mean 0.6, t 6, p 0.105: none
    {"F", {0.1, 0.3, 0.2}},                  // mean 0.2, t 3.464, p 0.0742: none
};

}  // namespace

TEST_CASE("per-subject directional asymmetry: t-tests and sides as computed by hand") {
  const DirectionalAsymmetrySummary s = SummariseDirectionalAsymmetry(kSubjects);
  REQUIRE(s.subjects.size() == 6);
  const SubjectDirectionalAsymmetry& a = s.subjects[0];
  CHECK(a.subject == "A");
  CHECK(a.values == 4);
  CHECK(a.mean == doctest::Approx(2.5));
  CHECK(Near(a.sd, 1.2909944487358056, 1e-14));
  CHECK(Near(a.t, 3.8729833462074169, 1e-14));
  CHECK(a.df == 3);
  CHECK(Near(a.p, 0.030466291662170991, 1e-12));
  CHECK(a.share_positive == 1.0);
  CHECK(a.side == "left");

  const SubjectDirectionalAsymmetry& b = s.subjects[1];
  CHECK(Near(b.t, -4.7067872433164168, 1e-14));
  CHECK(Near(b.p, 0.0092616967595144237, 1e-12));
  CHECK(b.share_positive == 0.0);
  CHECK(b.side == "right");

  CHECK(Near(s.subjects[2].p, 0.76883731031446386, 1e-12));
  CHECK(s.subjects[2].share_positive == 0.5);
  CHECK(s.subjects[2].side == "none");
  CHECK(std::isinf(s.subjects[3].t));
  CHECK(s.subjects[3].p == 0.0);
  CHECK(s.subjects[3].side == "left");
  CHECK(Near(s.subjects[4].p, 0.10513691342250686, 1e-12));
  CHECK(s.subjects[4].side == "none");
  CHECK(Near(s.subjects[5].p, 0.074179900227448538, 1e-12));
  CHECK(s.subjects[5].side == "none");

  CHECK(s.left == 2);
  CHECK(s.right == 1);
  CHECK(s.none == 3);
  CHECK(s.majority_side == "left");
  CHECK(s.same_side == 2);
  // Means: A, D, E, F positive, B, C negative: 4 of 6, p = 2 (1 + 6 + 15) / 64.
  CHECK(s.positive_means == 4);
  CHECK(s.nonzero_means == 6);
  CHECK(s.sign_test_p == doctest::Approx(0.6875));

  // A stricter alpha leaves A (p 0.030) without a side.
  DirectionalAsymmetryOptions strict;
  strict.alpha = 0.01;
  CHECK(SummariseDirectionalAsymmetry(kSubjects, strict).subjects[0].side == "none");

  const nlohmann::json j = ToJson(s);
  CHECK(j["subjects"][0]["side"] == "left");
  CHECK(j["subjects"][3]["t"].is_null());  // infinite
  CHECK(j["sides"]["none"] == 3);
  CHECK(j["sign_test"]["p"].get<double>() == doctest::Approx(0.6875));
}

TEST_CASE("a study whose subjects all favour one side has a small sign test p") {
  std::vector<SubjectSeries> all_left;
  for (int i = 0; i < 10; ++i) all_left.push_back({"s" + std::to_string(i), {0.1 * i + 0.5, 0.1 * i + 0.7, 0.1 * i + 0.6}});
  const DirectionalAsymmetrySummary s = SummariseDirectionalAsymmetry(all_left);
  CHECK(s.left == 10);
  CHECK(s.same_side == 10);
  CHECK(s.sign_test_p == doctest::Approx(2.0 / 1024));
}

TEST_CASE("condition contrasts: paired t-test across subjects as computed by hand") {
  // rest: s1 1, s2 2, s3 1.5, s4 3; smile: s1 2, s2 2.5, s3 3.5 and 2.5 (two sessions, mean 3);
  // speech: s1 only. smile - rest over s1..s3: 1, 0.5, 1.5 -> mean 1, sd 0.5, t = 2 sqrt(3), dz 2.
  const std::vector<ConditionValue> values = {
      {"s1", "rest", 1.0}, {"s2", "rest", 2.0},  {"s3", "rest", 1.5},  {"s4", "rest", 3.0},   {"s1", "smile", 2.0},
      {"s2", "smile", 2.5}, {"s3", "smile", 3.5}, {"s3", "smile", 2.5}, {"s1", "speech", 5.0},
  };
  const ConditionContrasts c = CompareConditions(values);
  REQUIRE(c.conditions.size() == 3);
  CHECK(c.conditions[0].condition == "rest");
  CHECK(c.conditions[0].subjects == 4);
  CHECK(c.conditions[0].mean == doctest::Approx(1.875));
  CHECK(Near(c.conditions[0].sd, std::sqrt(2.1875 / 3), 1e-14));
  CHECK(c.conditions[1].subjects == 3);
  CHECK(c.conditions[1].mean == doctest::Approx(2.5));
  CHECK(c.conditions[1].sd == doctest::Approx(0.5));
  CHECK(c.conditions[2].subjects == 1);
  CHECK(std::isnan(c.conditions[2].sd));

  REQUIRE(c.contrasts.size() == 3);
  const PairedContrast& smile = c.contrasts[0];
  CHECK(smile.condition_a == "rest");
  CHECK(smile.condition_b == "smile");
  CHECK(smile.subjects == 3);
  CHECK(smile.mean_difference == doctest::Approx(1.0));
  CHECK(smile.sd_difference == doctest::Approx(0.5));
  CHECK(Near(smile.t, 2 * std::sqrt(3.0), 1e-14));
  CHECK(smile.df == 2);
  CHECK(Near(smile.p, 0.074179900227448538, 1e-12));
  CHECK(smile.cohens_dz == doctest::Approx(2.0));

  const PairedContrast& speech = c.contrasts[1];  // rest vs speech: s1 only
  CHECK(speech.condition_b == "speech");
  CHECK(speech.subjects == 1);
  CHECK(speech.mean_difference == doctest::Approx(4.0));
  CHECK(std::isnan(speech.t));
  CHECK(std::isnan(speech.p));
  CHECK(std::isnan(speech.cohens_dz));
  CHECK(c.contrasts[2].condition_a == "smile");

  const nlohmann::json j = ToJson(c);
  CHECK(j["contrasts"][0]["difference"] == "b - a");
  CHECK(j["contrasts"][0]["cohens_dz"].get<double>() == doctest::Approx(2.0));
  CHECK(j["contrasts"][1]["p"].is_null());
  CHECK(j["conditions"][2]["sd"].is_null());
}

TEST_CASE("bad input to the study statistics is named") {
  CHECK(MessageOf([] { SummariseDirectionalAsymmetry({}); }) == "directional asymmetry: no subjects");
  CHECK(MessageOf([] { SummariseDirectionalAsymmetry({{"A", {1, 2}}, {"A", {3, 4}}}); }) ==
        "directional asymmetry: subject 'A' appears twice");
  CHECK(MessageOf([] { SummariseDirectionalAsymmetry({{"A", {1}}}); }) ==
        "directional asymmetry: subject 'A' has 1 values; the t-test needs at least 2");
  CHECK(MessageOf([] { SummariseDirectionalAsymmetry({{"A", {1, NAN}}}); }) ==
        "directional asymmetry: subject 'A' value 1 is not finite");
  CHECK(MessageOf([] { SummariseDirectionalAsymmetry({{"", {1, 2}}}); }) == "directional asymmetry: subject 0 has no name");
  DirectionalAsymmetryOptions bad;
  bad.alpha = 1.5;
  CHECK(MessageOf([&] { SummariseDirectionalAsymmetry(kSubjects, bad); }, ErrorKind::kUsage) ==
        "directional asymmetry: alpha must be in (0, 1), got 1.500000");
  CHECK(DirectionalAsymmetryOptions().Check(nullptr));

  CHECK(MessageOf([] { CompareConditions({}); }) == "condition contrasts: no values");
  CHECK(MessageOf([] { CompareConditions({{"s1", "rest", 1}, {"", "rest", 2}}); }) == "condition contrasts: row 1 has no subject");
  CHECK(MessageOf([] { CompareConditions({{"s1", "", 1}}); }) == "condition contrasts: row 0 (subject 's1') has no condition");
  CHECK(MessageOf([] { CompareConditions({{"s1", "rest", INFINITY}}); }) ==
        "condition contrasts: row 0 (subject 's1', condition 'rest') is not finite");
}
