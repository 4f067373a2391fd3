// Expectation propagation for censored readings (README.md, "Censored readings"): a poll with no
// reply says y = f + eps < c (the cutoff), a Tobit / probit likelihood Phi((c - f) / sn). EP
// replaces it by a Gaussian site N(f | nu / tau, 1 / tau) whose moments match the tilted
// distribution (cavity times likelihood); Rasmussen & Williams section 3.6 (their eq. 3.58 with
// y = -1 and f shifted by c, scaled by sn). Pure arithmetic, shared by the map and its tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

namespace commap::estimation {

// A site in natural parameters: precision tau (1/dB^2) and precision times mean nu.
struct CensoredSite {
  double tau = 0.0;
  double nu = 0.0;
};

// A site's precision at most 100 /dB^2 (sd 0.1 dB): a censored reading never pins f harder
// than a reading would.
inline constexpr double kMaxSiteTau = 100.0;
// A site below 1e-6 /dB^2 (sd 1000 dB) says nothing the map can use: the posterior leaves it out.
inline constexpr double kMinSiteTau = 1e-6;

// phi(z) / Phi(z), stable for very negative z (where both underflow): the inverse Mills ratio
// of -z, asymptotically -z + 1 / (-z) for z -> -inf.
inline double normal_hazard_ratio(double z) {
  if (z < -30.0) {
    const double t = -z;
    return t + 1.0 / t - 2.0 / (t * t * t);
  }
  const double phi = std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi);
  const double cdf = 0.5 * std::erfc(-z / std::numbers::sqrt2);
  return phi / cdf;
}

// One damped EP update of `old` from the posterior marginal N(mean, var) of f at the reading
// (the old site included), for a censored reading below `cutoff` with reading noise
// `noise_var`. damping in (0, 1]: the new natural parameters are (1 - damping) old +
// damping computed. A cavity that is not positive (rounding) keeps the old site.
inline CensoredSite update_censored_site(CensoredSite old, double mean, double var, double cutoff, double noise_var,
                                         double damping) {
  if (!(var > 0.0) || !std::isfinite(mean)) return old;
  const double cav_tau = 1.0 / var - old.tau;
  if (!(cav_tau > 0.0)) return old;
  const double cav_v = 1.0 / cav_tau;
  const double cav_m = (mean / var - old.nu) * cav_v;
  const double s2 = cav_v + noise_var, s = std::sqrt(s2);
  const double z = (cutoff - cav_m) / s;
  const double r = normal_hazard_ratio(z);
  const double mean_t = cav_m - cav_v * r / s;
  const double var_t = cav_v - cav_v * cav_v * r * (z + r) / s2;
  CensoredSite fresh;
  if (var_t > 0.0 && var_t < cav_v) {
    // cavity x site = tilted: tau = 1/var_t - 1/cav_v, nu = mean_t/var_t - cav_m/cav_v. A capped
    // tau keeps the site's mean nu / tau.
    const double tau = 1.0 / var_t - cav_tau;
    const double site_mean = (mean_t / var_t - cav_m * cav_tau) / tau;
    fresh.tau = std::min(tau, kMaxSiteTau);
    fresh.nu = fresh.tau * site_mean;
  }
  return {(1.0 - damping) * old.tau + damping * fresh.tau, (1.0 - damping) * old.nu + damping * fresh.nu};
}

}  // namespace commap::estimation
