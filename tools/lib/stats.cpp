// Incomplete beta, F and t distributions, one-way ANOVA, mean and confidence interval
// (stats.hpp).
#include "tools/lib/stats.hpp"

#include <cmath>
#include <limits>

namespace commap::tools {

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// The continued fraction of I_x(a, b) (Numerical Recipes' betacf, modified Lentz): converges
// fast for x < (a + 1) / (a + b + 2).
double beta_continued_fraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300;
  constexpr double kEps = 1e-16;
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0, d = 1.0 - qab * x / qap;
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  // The number of terms grows like sqrt(max(a, b)); 100000 covers any degrees of freedom a
  // report meets (millions of values).
  for (int m = 1; m <= 100000; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < kEps) break;
  }
  return h;
}

}  // namespace

double regularized_incomplete_beta(double a, double b, double x) {
  if (!(a > 0.0) || !(b > 0.0) || !(x >= 0.0) || !(x <= 1.0) || !std::isfinite(a) || !std::isfinite(b)) return kNan;
  if (x == 0.0) return 0.0;
  if (x == 1.0) return 1.0;
  // x^a (1 - x)^b / (a B(a, b)), in logs so that large a, b do not overflow.
  const double log_front = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  if (x < (a + 1.0) / (a + b + 2.0)) return std::exp(log_front) * beta_continued_fraction(a, b, x) / a;
  // The symmetry I_x(a, b) = 1 - I_{1-x}(b, a) where the fraction converges slowly.
  return 1.0 - std::exp(log_front) * beta_continued_fraction(b, a, 1.0 - x) / b;
}

double f_cdf(double f, double d1, double d2) {
  if (std::isnan(f) || !(d1 > 0.0) || !(d2 > 0.0)) return kNan;
  if (f <= 0.0) return 0.0;
  if (std::isinf(f)) return 1.0;
  return regularized_incomplete_beta(d1 / 2.0, d2 / 2.0, d1 * f / (d1 * f + d2));
}

double f_sf(double f, double d1, double d2) {
  if (std::isnan(f) || !(d1 > 0.0) || !(d2 > 0.0)) return kNan;
  if (f <= 0.0) return 1.0;
  if (std::isinf(f)) return 0.0;
  // The upper tail directly (not 1 - cdf): small p-values keep their digits.
  return regularized_incomplete_beta(d2 / 2.0, d1 / 2.0, d2 / (d2 + d1 * f));
}

double t_cdf(double t, double nu) {
  if (std::isnan(t) || !(nu > 0.0)) return kNan;
  if (std::isinf(t)) return t > 0 ? 1.0 : 0.0;
  const double tail = 0.5 * regularized_incomplete_beta(nu / 2.0, 0.5, nu / (nu + t * t));  // P(T > |t|)
  return t >= 0.0 ? 1.0 - tail : tail;
}

double t_quantile(double p, double nu) {
  if (!(p > 0.0) || !(p < 1.0) || !(nu > 0.0)) return kNan;
  if (p == 0.5) return 0.0;
  if (p < 0.5) return -t_quantile(1.0 - p, nu);
  double lo = 0.0, hi = 1.0;
  while (t_cdf(hi, nu) < p && hi < 1e300) hi *= 2.0;
  // Bisection to the last bit: t_cdf is monotone, and a report calls this a few times.
  for (int i = 0; i < 2000 && hi - lo > 1e-15 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (t_cdf(mid, nu) < p) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

Anova one_way_anova(const std::vector<std::vector<double>>& groups) {
  Anova r;
  std::size_t k = 0, n = 0;
  double total = 0.0;
  for (const auto& g : groups) {
    if (g.empty()) continue;
    ++k;
    n += g.size();
    for (double v : g) total += v;
  }
  if (k < 2 || n <= k) return r;
  const double grand = total / static_cast<double>(n);
  double ss_between = 0.0, ss_within = 0.0;
  for (const auto& g : groups) {
    if (g.empty()) continue;
    double s = 0.0;
    for (double v : g) s += v;
    const double m = s / static_cast<double>(g.size());
    ss_between += static_cast<double>(g.size()) * (m - grand) * (m - grand);
    for (double v : g) ss_within += (v - m) * (v - m);
  }
  r.df_between = static_cast<double>(k - 1);
  r.df_within = static_cast<double>(n - k);
  if (ss_within == 0.0 && ss_between == 0.0) return r;  // every value equal: F = 0/0
  r.valid = true;
  if (ss_within == 0.0) {
    r.f = std::numeric_limits<double>::infinity();
    r.p = 0.0;
    return r;
  }
  r.f = (ss_between / r.df_between) / (ss_within / r.df_within);
  r.p = f_sf(r.f, r.df_between, r.df_within);
  return r;
}

MeanCi mean_ci(std::span<const double> values, double level) {
  MeanCi r;
  r.n = values.size();
  if (r.n == 0) return r;
  double s = 0.0;
  for (double v : values) s += v;
  r.mean = s / static_cast<double>(r.n);
  if (r.n < 2) return r;
  double ss = 0.0;
  for (double v : values) ss += (v - r.mean) * (v - r.mean);
  r.sd = std::sqrt(ss / static_cast<double>(r.n - 1));
  const double t = t_quantile(0.5 + level / 2.0, static_cast<double>(r.n - 1));
  r.half = t * r.sd / std::sqrt(static_cast<double>(r.n));
  return r;
}

}  // namespace commap::tools
