// The map model's priors (README.md, "Model"): a Gaussian prior on the mean's coefficients beta,
// integrated out in closed form, and weakly informative log-normal priors on the lengthscale,
// the signal sd and the noise sd, under which the fit is a MAP estimate. One place, so the fit,
// the posterior, the gradient and the reference test in tests/ all use the same numbers.
#pragma once

#include <cmath>

#include "estimation/types.hpp"

namespace commap::estimation {

// The largest signal and noise variance a fit may take (dB^2; sd 316 dB), the map file's
// limit: a fit never produces a map its file would refuse.
inline constexpr double kMaxModelVariance = 1e5;

// log p(log x) of a log-normal with its median and a log sd above it and another below it (a
// split log-normal), up to a constant. Below-sd 0 = flat below the median. The variances are
// held more firmly above their centre than below: a small value is what a mean that explains
// the data should get (the seed's own model leaves a residual field of 0.2 dB), a large one is
// a fit running away.
struct LogNormalPrior {
  double median = 1.0;
  double log_sd = 1.0;        // above the median
  double log_sd_below = 1.0;  // below it; 0: flat
  // The log sd on x's side of the median (0: flat there).
  double sd_at(double t) const { return t >= 0.0 ? log_sd : log_sd_below; }
  double log_density(double x) const {
    const double t = std::log(x) - std::log(median), sd = sd_at(t);
    return sd > 0.0 ? -0.5 * (t / sd) * (t / sd) : 0.0;
  }
  // d log p / d log x.
  double d_log(double x) const {
    const double t = std::log(x) - std::log(median), sd = sd_at(t);
    return sd > 0.0 ? -t / (sd * sd) : 0.0;
  }
};

// Physically plausible centres:
//  - lengthscale 8 m: room scale, where indoor shadowing decorrelates (0.4-160 m within 2 sd);
//  - signal sd 5 dB: typical indoor shadowing (0.1-37 dB within 2 sd, log sd 2 below, 1 above);
//  - noise sd 2 dB: typical RSSI noise of a WiFi card; anything below, up to 15 dB within 2 sd.
// With hundreds of readings the likelihood dominates all three; with ten they keep the fit
// from running away (a signal variance of 1e5 dB^2 where readings do not constrain it).
// A log sd of 1 both ways on the signal sd pulled the seed's own model (residual sd 0.2 dB) to
// 0.7 dB, with 10-16 % more RMSE; flat below let a corner's 36 readings claim no residual field
// at all (s2 = 2e-4 dB^2, cover95 0.83 on the building): log sd 2 below is between the two.
inline constexpr LogNormalPrior kLengthscalePrior{8.0, 1.5, 1.5};
inline constexpr LogNormalPrior kSignalSdPrior{5.0, 1.0, 2.0};
inline constexpr LogNormalPrior kNoiseSdPrior{2.0, 1.0, 0.0};

// Log prior of the variances (the sd's prior at sqrt(var)).
inline double log_prior_variances(double signal_var, double noise_var) {
  return kSignalSdPrior.log_density(std::sqrt(signal_var)) + kNoiseSdPrior.log_density(std::sqrt(noise_var));
}

// beta ~ N(mean, diag(sd^2)) for the mean's features (mean_function.hpp):
//  - map-aware: -40 dBm at 1 m (sd 10), exponent 2.5 (sd 1: free space 2 to cluttered 3.5 and
//    beyond), 4 dB a wall (sd 3: drywall to concrete);
//  - path loss: the same, with the walls absorbed into a steeper exponent, 3 (sd 1.5);
//  - constant: -65 dBm (sd 15), the middle of what a WiFi card reports above its cutoff.
// The seed's signal (-38 dBm, 2.3, 3.37 dB) is within one sd of the map-aware prior.
struct BetaPrior {
  double mean[3] = {};
  double sd[3] = {1.0, 1.0, 1.0};
};
inline BetaPrior beta_prior(MeanKind k) {
  switch (k) {
    case MeanKind::kConstant: return {{-65.0, 0.0, 0.0}, {15.0, 1.0, 1.0}};
    case MeanKind::kPathLoss: return {{-40.0, 3.0, 0.0}, {10.0, 1.5, 1.0}};
    case MeanKind::kMapAware: break;
  }
  return {{-40.0, 2.5, 4.0}, {10.0, 1.0, 3.0}};
}

// One wall piece's loss about the common wall loss (dB^2), before readings cross it: sd 2.4 dB
// (partitions measured indoors range from about 1.5 dB for cloth to 13 dB for concrete, so a
// wall's loss is known within a few dB from its type, and the map does not know the type). The
// variance the map gives the offsets shrinks from this towards the cross-validated tau^2 as
// readings cross more pieces: kWallPiecePriorWeight pieces' worth of evidence (README.md, "Wall
// pieces"). Without it a map with no offsets (the first minutes: too few crossings for the
// cross-validation to prefer any) gave a 5-wall pair no variance for its walls at all.
inline constexpr double kWallPiecePriorVar = 6.0;
inline constexpr double kWallPiecePriorWeight = 5.0;

// The lengthscale(s)' log prior: one for a shared lengthscale, one per axis for ARD.
inline double log_prior_lengthscales(KernelKind kind, const double lengthscale[2]) {
  double lp = kLengthscalePrior.log_density(lengthscale[0]);
  if (!shared_lengthscale(kind)) lp += kLengthscalePrior.log_density(lengthscale[1]);
  return lp;
}

}  // namespace commap::estimation
