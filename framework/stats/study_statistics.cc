#include "framework/stats/study_statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "framework/stats/distributions.h"
#include "framework/util/errors.h"

namespace hemiface {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct OneSampleT {
  int64_t n = 0;
  double mean = kNaN, sd = kNaN, t = kNaN, p = kNaN;
};

// One-sample t-test of mean 0. A series without variation has t = +-inf (p = 0) when its
// mean is not 0 and t = NaN when it is: the limits of the statistic, not an error.
OneSampleT TestMeanZero(const std::vector<double>& values) {
  OneSampleT test;
  test.n = static_cast<int64_t>(values.size());
  if (values.empty()) return test;
  double sum = 0;
  for (double v : values) sum += v;
  test.mean = sum / static_cast<double>(test.n);
  if (test.n < 2) return test;
  double ss = 0;
  for (double v : values) ss += (v - test.mean) * (v - test.mean);
  test.sd = std::sqrt(ss / static_cast<double>(test.n - 1));
  if (test.sd > 0) {
    test.t = test.mean / (test.sd / std::sqrt(static_cast<double>(test.n)));
  } else if (test.mean != 0) {
    test.t = std::copysign(std::numeric_limits<double>::infinity(), test.mean);
  }
  test.p = StudentTTwoSidedP(test.t, static_cast<double>(test.n - 1));
  return test;
}

nlohmann::json Number(double value) { return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr); }

}  // namespace

bool DirectionalAsymmetryOptions::Check(std::string* error) const {
  if (alpha > 0 && alpha < 1) return true;
  if (error) *error = "directional asymmetry: alpha must be in (0, 1), got " + std::to_string(alpha);
  return false;
}

DirectionalAsymmetrySummary SummariseDirectionalAsymmetry(const std::vector<SubjectSeries>& series,
                                                          const DirectionalAsymmetryOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw Error(ErrorKind::kUsage, error);
  auto fail = [](const std::string& what) { throw Error(ErrorKind::kData, "directional asymmetry: " + what); };
  if (series.empty()) fail("no subjects");
  std::set<std::string> seen;
  DirectionalAsymmetrySummary summary;
  for (size_t k = 0; k < series.size(); ++k) {
    const SubjectSeries& s = series[k];
    if (s.subject.empty()) fail("subject " + std::to_string(k) + " has no name");
    if (!seen.insert(s.subject).second) fail("subject '" + s.subject + "' appears twice");
    if (s.values.size() < 2)
      fail("subject '" + s.subject + "' has " + std::to_string(s.values.size()) + " values; the t-test needs at least 2");
    size_t positive = 0;
    for (size_t i = 0; i < s.values.size(); ++i) {
      if (!std::isfinite(s.values[i])) fail("subject '" + s.subject + "' value " + std::to_string(i) + " is not finite");
      positive += s.values[i] > 0 ? 1 : 0;
    }
    const OneSampleT test = TestMeanZero(s.values);
    SubjectDirectionalAsymmetry d;
    d.subject = s.subject;
    d.values = test.n;
    d.mean = test.mean;
    d.sd = test.sd;
    d.share_positive = static_cast<double>(positive) / static_cast<double>(test.n);
    d.t = test.t;
    d.df = test.n - 1;
    d.p = test.p;
    d.side = !(test.p < options.alpha) ? "none" : test.mean > 0 ? "left" : "right";
    (d.side == "left" ? summary.left : d.side == "right" ? summary.right : summary.none) += 1;
    if (test.mean != 0) {
      ++summary.nonzero_means;
      summary.positive_means += test.mean > 0 ? 1 : 0;
    }
    summary.subjects.push_back(d);
  }
  summary.majority_side = summary.left > summary.right ? "left" : summary.right > summary.left ? "right" : "none";
  summary.same_side = std::max(summary.left, summary.right);
  summary.sign_test_p = SignTestTwoSidedP(summary.positive_means, summary.nonzero_means);
  return summary;
}

ConditionContrasts CompareConditions(const std::vector<ConditionValue>& values) {
  auto fail = [](const std::string& what) { throw Error(ErrorKind::kData, "condition contrasts: " + what); };
  if (values.empty()) fail("no values");
  std::vector<std::string> conditions, subjects;  // in order of first appearance
  std::set<std::string> seen_subjects;
  // [condition][subject] -> {sum, count}
  std::map<std::string, std::map<std::string, std::pair<double, int>>> cells;
  for (size_t k = 0; k < values.size(); ++k) {
    const ConditionValue& v = values[k];
    if (v.subject.empty()) fail("row " + std::to_string(k) + " has no subject");
    if (v.condition.empty()) fail("row " + std::to_string(k) + " (subject '" + v.subject + "') has no condition");
    if (!std::isfinite(v.value))
      fail("row " + std::to_string(k) + " (subject '" + v.subject + "', condition '" + v.condition + "') is not finite");
    if (!cells.count(v.condition)) conditions.push_back(v.condition);
    if (seen_subjects.insert(v.subject).second) subjects.push_back(v.subject);
    std::pair<double, int>& cell = cells[v.condition][v.subject];
    cell.first += v.value;
    cell.second += 1;
  }
  auto subject_mean = [&](const std::string& condition, const std::string& subject, double* mean) {
    const auto& by_subject = cells.at(condition);
    const auto found = by_subject.find(subject);
    if (found == by_subject.end()) return false;
    *mean = found->second.first / found->second.second;
    return true;
  };

  ConditionContrasts result;
  for (const std::string& condition : conditions) {
    std::vector<double> means;
    for (const std::string& subject : subjects) {
      double mean;
      if (subject_mean(condition, subject, &mean)) means.push_back(mean);
    }
    ConditionSummary c;
    c.condition = condition;
    c.subjects = static_cast<int64_t>(means.size());
    const OneSampleT descriptive = TestMeanZero(means);
    c.mean = descriptive.mean;
    c.sd = descriptive.sd;
    result.conditions.push_back(c);
  }
  for (size_t a = 0; a < conditions.size(); ++a) {
    for (size_t b = a + 1; b < conditions.size(); ++b) {
      std::vector<double> differences;
      for (const std::string& subject : subjects) {
        double mean_a, mean_b;
        if (subject_mean(conditions[a], subject, &mean_a) && subject_mean(conditions[b], subject, &mean_b))
          differences.push_back(mean_b - mean_a);
      }
      const OneSampleT test = TestMeanZero(differences);
      PairedContrast c;
      c.condition_a = conditions[a];
      c.condition_b = conditions[b];
      c.subjects = test.n;
      c.mean_difference = test.mean;
      c.sd_difference = test.sd;
      c.t = test.t;
      c.df = std::max<int64_t>(test.n - 1, 0);
      c.p = test.p;
      // Without variation dz has the same limit as t: +-inf, or NaN for all-zero differences.
      c.cohens_dz = test.n < 2 ? kNaN : test.sd > 0 ? test.mean / test.sd : test.t;
      result.contrasts.push_back(c);
    }
  }
  return result;
}

nlohmann::json ToJson(const DirectionalAsymmetrySummary& s) {
  nlohmann::json subjects = nlohmann::json::array();
  for (const SubjectDirectionalAsymmetry& d : s.subjects)
    subjects.push_back({{"subject", d.subject}, {"values", d.values}, {"mean", Number(d.mean)}, {"sd", Number(d.sd)},
                        {"share_positive", d.share_positive}, {"t", Number(d.t)}, {"df", d.df}, {"p", Number(d.p)},
                        {"side", d.side}});
  return {{"subjects", subjects},
          {"sides", {{"left", s.left}, {"right", s.right}, {"none", s.none}}},
          {"majority_side", s.majority_side},
          {"same_side", s.same_side},
          {"sign_test", {{"positive_means", s.positive_means}, {"nonzero_means", s.nonzero_means}, {"p", Number(s.sign_test_p)}}}};
}

nlohmann::json ToJson(const ConditionContrasts& c) {
  nlohmann::json conditions = nlohmann::json::array(), contrasts = nlohmann::json::array();
  for (const ConditionSummary& s : c.conditions)
    conditions.push_back({{"condition", s.condition}, {"subjects", s.subjects}, {"mean", Number(s.mean)}, {"sd", Number(s.sd)}});
  for (const PairedContrast& p : c.contrasts)
    contrasts.push_back({{"a", p.condition_a}, {"b", p.condition_b}, {"difference", "b - a"}, {"subjects", p.subjects},
                         {"mean_difference", Number(p.mean_difference)}, {"sd_difference", Number(p.sd_difference)},
                         {"t", Number(p.t)}, {"df", p.df}, {"p", Number(p.p)}, {"cohens_dz", Number(p.cohens_dz)}});
  return {{"conditions", conditions}, {"contrasts", contrasts}};
}

}  // namespace hemiface
