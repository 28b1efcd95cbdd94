#include "framework/stats/distributions.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hemiface {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The continued fraction of I_x(a, b) (Numerical Recipes' betacf), by the modified Lentz
// method. It converges fast for x < (a + 1) / (a + b + 2), in O(sqrt(max(a, b))) steps, so the
// step limit is far above what ANOVA degrees of freedom need; NaN if it is still not reached.
double IncompleteBetaContinuedFraction(double a, double b, double x) {
  constexpr int kMaxSteps = 1000000;
  constexpr double kEpsilon = 1e-15;
  constexpr double kTiny = 1e-300;
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0;
  double d = 1.0 - qab * x / qap;
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= kMaxSteps; ++m) {
    const double m2 = 2.0 * m;
    // Even step of the fraction.
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    // Odd step.
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1.0) < kEpsilon) return h;
  }
  return kNaN;
}

}  // namespace

double RegularisedIncompleteBeta(double a, double b, double x) {
  if (!(a > 0 && b > 0 && x >= 0 && x <= 1) || std::isinf(a) || std::isinf(b)) return kNaN;
  if (x == 0) return 0;
  if (x == 1) return 1;
  // x^a (1 - x)^b / (a B(a, b)) is the prefactor; logs keep it finite for large a, b.
  const double log_front = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  const double front = std::exp(log_front);
  // Use the fraction where it converges, and the symmetry I_x(a, b) = 1 - I_{1-x}(b, a)
  // elsewhere; the directly computed side is the small tail, which keeps its precision.
  if (x < (a + 1.0) / (a + b + 2.0)) return front * IncompleteBetaContinuedFraction(a, b, x) / a;
  return 1.0 - front * IncompleteBetaContinuedFraction(b, a, 1.0 - x) / b;
}

double StudentTTwoSidedP(double t, double df) {
  if (std::isnan(t) || !(df > 0)) return kNaN;
  if (std::isinf(t)) return 0.0;
  return RegularisedIncompleteBeta(0.5 * df, 0.5, df / (df + t * t));
}

double StudentTCdf(double t, double df) {
  const double tail = 0.5 * StudentTTwoSidedP(t, df);
  return t > 0 ? 1.0 - tail : tail;
}

double FCdf(double f, double df1, double df2) {
  if (std::isnan(f) || !(df1 > 0 && df2 > 0)) return kNaN;
  if (f <= 0) return 0.0;
  if (std::isinf(f)) return 1.0;
  return RegularisedIncompleteBeta(0.5 * df1, 0.5 * df2, df1 * f / (df1 * f + df2));
}

double FUpperTail(double f, double df1, double df2) {
  if (std::isnan(f) || !(df1 > 0 && df2 > 0)) return kNaN;
  if (f <= 0) return 1.0;
  if (std::isinf(f)) return 0.0;
  return RegularisedIncompleteBeta(0.5 * df2, 0.5 * df1, df2 / (df2 + df1 * f));
}

double SignTestTwoSidedP(int64_t successes, int64_t trials) {
  if (trials < 0 || successes < 0 || successes > trials) return kNaN;
  if (trials == 0) return 1.0;
  const int64_t smaller = std::min(successes, trials - successes);
  // P(X <= k) for X ~ Binomial(n, 1/2) is I_{1/2}(n - k, k + 1); here k <= n / 2 < n.
  const double lower_tail =
      RegularisedIncompleteBeta(static_cast<double>(trials - smaller), static_cast<double>(smaller) + 1.0, 0.5);
  return std::min(1.0, 2.0 * lower_tail);
}

}  // namespace hemiface
