#pragma once
// Agreement between two series of the same quantity measured two ways (two trackers on the
// same frames): correlation, intraclass correlation and Bland-Altman limits of agreement.

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

namespace hemiface {

// Spearman's rank correlation: Pearson of the ranks, ties given their average rank. NaN
// when fewer than 2 pairs or a series is constant. requires: a.size() == b.size().
double SpearmanCorrelation(const std::vector<double>& a, const std::vector<double>& b);

// Intraclass correlations of n targets (rows) rated by k raters (columns), from the two-way
// ANOVA mean squares (Shrout & Fleiss 1979): between targets BMS, between raters JMS,
// residual EMS.
//   ICC(2,1), two-way random, absolute agreement, single rater:
//       (BMS - EMS) / (BMS + (k - 1) EMS + k (JMS - EMS) / n)
//   ICC(3,1), two-way mixed, consistency, single rater: (BMS - EMS) / (BMS + (k - 1) EMS)
// NaN when n < 2, k < 2 or the denominator is 0.
struct IntraclassCorrelation {
  double icc21 = 0, icc31 = 0;
};
IntraclassCorrelation ComputeIcc(const Eigen::MatrixXd& ratings);

// Bland-Altman: the differences d = a - b; bias = mean d, sd = their sample standard
// deviation, 95% limits of agreement = bias -+ 1.96 sd. NaN fields for fewer than 2 pairs.
struct BlandAltman {
  double bias = 0, sd = 0, lower = 0, upper = 0;
};
BlandAltman ComputeBlandAltman(const std::vector<double>& a, const std::vector<double>& b);

// Everything above for one pair of series.
struct Agreement {
  int64_t pairs = 0;
  double pearson = 0, spearman = 0;
  IntraclassCorrelation icc;
  BlandAltman bland_altman;
};
Agreement ComputeAgreement(const std::vector<double>& a, const std::vector<double>& b);

// {"pairs", "pearson", "spearman", "icc_2_1", "icc_3_1", "bland_altman": {"bias", "sd",
// "lower", "upper"}}; NaN is written as null.
nlohmann::json ToJson(const Agreement& agreement);


}  // namespace hemiface
