// The statistics of experiment reports: the regularized incomplete beta function and from it
// the F and Student t distributions, one-way ANOVA, and means with t confidence intervals.
// Written here (no statistics library in the build); checked against scipy in
// tests/tools/stats_test.cpp.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace commap::tools {

// I_x(a, b), the regularized incomplete beta function, for a, b > 0 and x in [0, 1]
// (NaN outside). Continued fraction (modified Lentz) on the side where it converges fast.
double regularized_incomplete_beta(double a, double b, double x);

// P(F <= f) and P(F > f) for the F distribution with d1, d2 degrees of freedom.
double f_cdf(double f, double d1, double d2);
double f_sf(double f, double d1, double d2);

// P(T <= t) for Student's t with nu degrees of freedom, and its quantile (inverse) at p in (0, 1).
double t_cdf(double t, double nu);
double t_quantile(double p, double nu);

struct Anova {
  double f = 0.0;         // F statistic: between-group over within-group mean square
  double p = 0.0;         // P(F > f): the p-value
  double df_between = 0;  // k - 1
  double df_within = 0;   // N - k
  bool valid = false;     // false with fewer than 2 groups, fewer than k + 1 values, or no variance at all
};

// One-way ANOVA over the groups (as scipy.stats.f_oneway): groups with no value are ignored.
// No variance within the groups but some between them gives F = inf and p = 0.
Anova one_way_anova(const std::vector<std::vector<double>>& groups);

struct MeanCi {
  std::size_t n = 0;
  double mean = 0.0;
  double sd = 0.0;    // sample standard deviation (n - 1); 0 for n = 1
  double half = 0.0;  // half-width of the two-sided confidence interval (t, n - 1 dof); 0 for n = 1
};

// Mean, standard deviation and the `level` (e.g. 0.95) confidence interval of the mean.
MeanCi mean_ci(std::span<const double> values, double level = 0.95);

}  // namespace commap::tools
