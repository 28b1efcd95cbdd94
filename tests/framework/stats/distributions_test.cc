#include "framework/stats/distributions.h"

#include <doctest/doctest.h>

#include <cmath>

using namespace hemiface;

// Reference values: mpmath 1.3.0 at 40 digits, betainc(a, b, 0, x, regularized=True); for the
// large integer parameters, where mpmath's series does not converge, the exact binomial sum
// I_x(a, b) = P(Binomial(a + b - 1, x) >= a).
namespace {
bool Near(double value, double expected, double relative) {
  return std::fabs(value - expected) <= relative * std::fabs(expected);
}
}  // namespace

TEST_CASE("incomplete beta: closed forms and mpmath values") {
  // I_0.4(2, 3) = sum_{j=2..4} C(4, j) 0.4^j 0.6^(4-j) = 0.5248.
  CHECK(Near(RegularisedIncompleteBeta(2, 3, 0.4), 0.5248, 1e-14));
  // I_x(1/2, 1/2) = (2 / pi) asin(sqrt(x)).
  CHECK(Near(RegularisedIncompleteBeta(0.5, 0.5, 0.1), 2 / M_PI * std::asin(std::sqrt(0.1)), 1e-13));
  CHECK(Near(RegularisedIncompleteBeta(10, 20, 0.6), 0.9984777778269128886, 1e-13));
  CHECK(Near(RegularisedIncompleteBeta(5000, 6000, 0.4545), 0.4964120256993851222, 1e-10));
  CHECK(RegularisedIncompleteBeta(3, 4, 0) == 0.0);
  CHECK(RegularisedIncompleteBeta(3, 4, 1) == 1.0);
  CHECK(std::isnan(RegularisedIncompleteBeta(0, 4, 0.5)));
  CHECK(std::isnan(RegularisedIncompleteBeta(3, 4, 1.5)));
}

TEST_CASE("Student t: pt values of R / mpmath") {
  CHECK(Near(StudentTCdf(2.0, 10), 0.9633059826146298172, 1e-13));
  CHECK(Near(StudentTCdf(-1.5, 3), 0.1152919326224115261, 1e-13));
  // One degree of freedom is the Cauchy distribution: 1/2 + atan(t) / pi.
  CHECK(Near(StudentTCdf(0.5, 1), 0.5 + std::atan(0.5) / M_PI, 1e-13));
  CHECK(Near(StudentTCdf(3.2, 200), 0.9992008231292849292, 1e-13));
  CHECK(StudentTCdf(0.0, 7) == doctest::Approx(0.5));
  // A small two-sided p keeps its precision (it is not 1 - something near 1).
  CHECK(Near(StudentTTwoSidedP(6.0, 25), 2.885327658898859772e-6, 1e-11));
  CHECK(StudentTTwoSidedP(-6.0, 25) == StudentTTwoSidedP(6.0, 25));
  CHECK(StudentTTwoSidedP(INFINITY, 5) == 0.0);
  CHECK(std::isnan(StudentTTwoSidedP(NAN, 5)));
  CHECK(std::isnan(StudentTTwoSidedP(1.0, 0)));
}

TEST_CASE("Fisher F: pf values of R / mpmath, and large Procrustes ANOVA degrees of freedom") {
  // pf(3, 2, 10) = 1 - (1 + 2 * 3 / 10)^-5 exactly.
  CHECK(Near(FCdf(3.0, 2, 10), 1.0 - std::pow(1.6, -5), 1e-14));
  CHECK(Near(FCdf(3.0, 2, 10), 0.904632568359375, 1e-14));
  CHECK(Near(FCdf(0.8, 5, 7), 0.4169507411736266347, 1e-13));
  CHECK(Near(FUpperTail(25, 3, 40), 2.823715181551331742e-9, 1e-11));
  CHECK(Near(FUpperTail(3.0, 2, 10) + FCdf(3.0, 2, 10), 1.0, 1e-15));
  // Goodall's F of a 68-point face: 66 dimensions per component, many frames.
  CHECK(Near(FUpperTail(1.1, 66, 13200), 0.2702592358737174591, 1e-10));
  CHECK(Near(FUpperTail(1.02, 66, 200000), 0.4316959678899216573, 1e-9));
  CHECK(Near(FUpperTail(3.0, 66, 100000), 4.277607617271915401e-15, 1e-8));
  CHECK(FCdf(0.0, 3, 4) == 0.0);
  CHECK(FUpperTail(-1.0, 3, 4) == 1.0);
  CHECK(std::isnan(FUpperTail(2.0, -1, 4)));
}

TEST_CASE("sign test: exact binomial p-values as R's binom.test(k, n, 0.5)") {
  CHECK(Near(SignTestTwoSidedP(9, 10), 0.021484375, 1e-13));  // 2 * 11 / 1024
  CHECK(Near(SignTestTwoSidedP(1, 10), 0.021484375, 1e-13));
  CHECK(Near(SignTestTwoSidedP(0, 5), 0.0625, 1e-13));
  CHECK(SignTestTwoSidedP(3, 6) == 1.0);
  CHECK(Near(SignTestTwoSidedP(15, 20), 0.04138946533203125, 1e-13));
  CHECK(Near(SignTestTwoSidedP(70, 100), 7.850139645593669623e-5, 1e-11));
  CHECK(SignTestTwoSidedP(0, 0) == 1.0);
  CHECK(std::isnan(SignTestTwoSidedP(4, 3)));
}
