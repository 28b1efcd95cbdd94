#pragma once
// Statistics across the subjects of a study, from per-frame or per-session values of a
// measure: which side each subject's directional asymmetry favours and how consistently
// across subjects, and contrasts between conditions (e.g. rest vs smile) paired by subject.
// The shape-space analysis of the same question is framework/symmetry_anova.h.
//
// Frames of one video are serially correlated, so a t-test over frames treats them as more
// independent than they are and its p-value is optimistic; sessions (or per-video means) are
// the honest replicates. The across-subject tests (sign test, paired t) do not have this
// problem: their unit is the subject.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hemiface {

// A subject's signed asymmetry values, positive where the subject's LEFT side is the larger
// (more movement, higher corner, ...), negative where the right side is.
struct SubjectSeries {
  std::string subject;
  std::vector<double> values;
};

struct DirectionalAsymmetryOptions {
  double alpha = 0.05;  // a subject has a side when its one-sample t-test gives p < alpha

  // True when alpha is in (0, 1); otherwise names the field in *error.
  bool Check(std::string* error) const;
};

struct SubjectDirectionalAsymmetry {
  std::string subject;
  int64_t values = 0;
  double mean = 0, sd = 0;     // sd with n - 1
  double share_positive = 0;   // share of values > 0
  double t = 0;                // mean / (sd / sqrt(n)); +-inf for a constant non-zero series
  int64_t df = 0;              // n - 1
  double p = 0;                // two-sided; NaN for a constant zero series
  std::string side;            // "left" (mean > 0), "right" (mean < 0) or "none" (p >= alpha)
};

struct DirectionalAsymmetrySummary {
  std::vector<SubjectDirectionalAsymmetry> subjects;  // in input order
  int64_t left = 0, right = 0, none = 0;              // subjects by their side
  // The side more subjects have ("left", "right"; "none" on a tie) and how many have it.
  std::string majority_side;
  int64_t same_side = 0;
  // Sign test across subjects on the sign of their means (zero means left out): exact
  // two-sided binomial p with probability 1/2, on positive_means of nonzero_means.
  int64_t positive_means = 0, nonzero_means = 0;
  double sign_test_p = 1;
};

// Throws Error(kUsage) if options fail Check; Error(kData) for no subjects, a subject with an
// empty name, a repeated subject, fewer than 2 values or a non-finite value, naming it.
DirectionalAsymmetrySummary SummariseDirectionalAsymmetry(const std::vector<SubjectSeries>& series,
                                                          const DirectionalAsymmetryOptions& options = {});

// One value of a subject under a condition (e.g. a video's mean asymmetry).
struct ConditionValue {
  std::string subject;
  std::string condition;
  double value = 0;
};

struct ConditionSummary {
  std::string condition;
  int64_t subjects = 0;
  double mean = 0, sd = 0;  // of the subjects' means; sd NaN for one subject
};

// Paired t-test of condition_b - condition_a over the subjects that have both.
struct PairedContrast {
  std::string condition_a, condition_b;
  int64_t subjects = 0;
  double mean_difference = 0, sd_difference = 0;
  double t = 0;
  int64_t df = 0;
  double p = 0;
  double cohens_dz = 0;  // mean_difference / sd_difference
  // With fewer than 2 subjects sd, t, p and dz are NaN. Differences that do not vary give
  // t = dz = +-inf and p = 0 when they are not zero, NaN when they are (as for the subjects' t).
};

struct ConditionContrasts {
  std::vector<ConditionSummary> conditions;  // in order of first appearance
  std::vector<PairedContrast> contrasts;     // every pair (a before b in that order)
};

// Several values of one subject under one condition (sessions, videos) are averaged first,
// so every subject counts once. Throws Error(kData) for no values, an empty subject or
// condition name, or a non-finite value, naming the row.
ConditionContrasts CompareConditions(const std::vector<ConditionValue>& values);

// Non-finite numbers are written as null.
nlohmann::json ToJson(const DirectionalAsymmetrySummary& summary);
nlohmann::json ToJson(const ConditionContrasts& contrasts);

}  // namespace hemiface
