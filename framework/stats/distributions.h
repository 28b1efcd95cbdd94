#pragma once
// The distribution functions the study statistics need for p-values: Student t, Fisher F and
// the sign test, all through the regularised incomplete beta function (Numerical Recipes 3rd
// ed., section 6.4: the continued fraction evaluated by the modified Lentz method).
//
// Invalid arguments (NaN, degrees of freedom <= 0, trials < 0) give NaN, so that a statistic
// that is undefined for its data stays undefined through to its p-value. Pure functions,
// thread safe.

#include <cstdint>

namespace hemiface {

// I_x(a, b) = B(x; a, b) / B(a, b). requires a > 0, b > 0, 0 <= x <= 1 (else NaN).
// Accurate to ~1e-13 relative for the degrees of freedom of a Procrustes ANOVA (up to ~1e7).
double RegularisedIncompleteBeta(double a, double b, double x);

// P(T <= t) for Student's t with `df` degrees of freedom.
double StudentTCdf(double t, double df);

// P(|T| >= |t|): the two-sided p-value of a t statistic.
double StudentTTwoSidedP(double t, double df);

// P(F <= f) for Fisher's F with (df1, df2) degrees of freedom; 0 for f <= 0.
double FCdf(double f, double df1, double df2);

// P(F >= f): the p-value of an F statistic, computed directly (not as 1 - FCdf) so that
// small p-values keep their precision.
double FUpperTail(double f, double df1, double df2);

// Exact two-sided sign test: the p-value of `successes` out of `trials` under a binomial
// with probability 1/2, min(1, 2 * P(X <= min(k, n - k))). 1 for no trials.
double SignTestTwoSidedP(int64_t successes, int64_t trials);

}  // namespace hemiface
