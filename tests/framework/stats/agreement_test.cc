// Agreement statistics against values computed by hand and a textbook example.

#include <doctest/doctest.h>

#include <cmath>

#include "framework/stats/agreement.h"

namespace hemiface {
namespace {

TEST_CASE("ICC(2,1) and ICC(3,1) of Shrout & Fleiss (1979), Table 2: 6 targets, 4 judges") {
  Eigen::MatrixXd ratings(6, 4);
  ratings << 9, 2, 5, 8,  //
      6, 1, 3, 2,         //
      8, 4, 6, 8,         //
      7, 1, 2, 6,         //
      10, 5, 6, 9,        //
      6, 2, 4, 7;
  const IntraclassCorrelation icc = ComputeIcc(ratings);
  // The paper: ICC(2,1) = .29, ICC(3,1) = .71; from its mean squares BMS = 11.24,
  // JMS = 32.49, EMS = 1.02: 0.28976 and 0.71484.
  CHECK(icc.icc21 == doctest::Approx(0.289764).epsilon(1e-5));
  CHECK(icc.icc31 == doctest::Approx(0.714841).epsilon(1e-5));
  // Identical raters agree perfectly; a constant offset keeps consistency but not absolute agreement.
  Eigen::MatrixXd same(5, 2), shifted(5, 2);
  same << 1, 1, 2, 2, 3, 3, 5, 5, 8, 8;
  shifted << 1, 3, 2, 4, 3, 5, 5, 7, 8, 10;
  CHECK(ComputeIcc(same).icc21 == doctest::Approx(1.0));
  CHECK(ComputeIcc(same).icc31 == doctest::Approx(1.0));
  CHECK(ComputeIcc(shifted).icc31 == doctest::Approx(1.0));
  CHECK(ComputeIcc(shifted).icc21 < 0.9);
  CHECK(std::isnan(ComputeIcc(Eigen::MatrixXd(1, 2)).icc21));
}

TEST_CASE("Spearman's rank correlation, with and without ties") {
  // No ties: d = 0, -1, 1, -1, 1; rho = 1 - 6 * 4 / (5 * 24) = 0.8.
  CHECK(SpearmanCorrelation({10, 20, 30, 40, 50}, {1, 3, 2, 5, 4}) == doctest::Approx(0.8));
  // Ties: ranks of b are 1, 2, 3.5, 5, 3.5; Pearson of the ranks 0.820783.
  CHECK(SpearmanCorrelation({1, 2, 3, 4, 5}, {5, 6, 7, 8, 7}) == doctest::Approx(0.820783).epsilon(1e-5));
  // Monotonic but not linear: 1.
  CHECK(SpearmanCorrelation({1, 2, 3, 4}, {1, 8, 27, 64}) == doctest::Approx(1.0));
  CHECK(std::isnan(SpearmanCorrelation({1}, {2})));
  CHECK(std::isnan(SpearmanCorrelation({1, 2, 3}, {4, 4, 4})));
}

TEST_CASE("Bland-Altman bias and 95% limits of agreement") {
  // d = 1, 0, 2: bias 1, sd 1, limits 1 -+ 1.96.
  const BlandAltman ba = ComputeBlandAltman({10, 12, 14}, {9, 12, 12});
  CHECK(ba.bias == doctest::Approx(1.0));
  CHECK(ba.sd == doctest::Approx(1.0));
  CHECK(ba.lower == doctest::Approx(-0.96));
  CHECK(ba.upper == doctest::Approx(2.96));
  CHECK(std::isnan(ComputeBlandAltman({1}, {1}).bias));
}

TEST_CASE("one pair's agreement in JSON, NaN as null") {
  const Agreement a = ComputeAgreement({1, 2, 3, 4}, {1, 2, 3, 4});
  CHECK(a.pairs == 4);
  CHECK(a.pearson == doctest::Approx(1.0));
  CHECK(a.bland_altman.bias == 0.0);
  const nlohmann::json j = ToJson(ComputeAgreement({1}, {2}));
  CHECK(j["pairs"] == 1);
  CHECK(j["pearson"].is_null());
  CHECK(j["bland_altman"]["upper"].is_null());
}

}  // namespace
}  // namespace hemiface
