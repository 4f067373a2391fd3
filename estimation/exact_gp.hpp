// The exact GP of the seed paper (its Eq. 3, with the standard sign of the log-determinant),
// O(n^3) time and O(n^2) heap memory: the reference the sparse map is tested against, and a
// fit for small data sets. Not for the control loop (it allocates).
#pragma once

#include <span>

#include "estimation/eigen_config.hpp"
#include "estimation/types.hpp"

namespace commap::estimation {

// k(x, x') = s2 exp(-|dsrc|^2 / (2 ls^2) - |ddst|^2 / (2 ld^2)).
double kernel_value(const Hyperparameters& h, const LocationPair& a, const LocationPair& b);
// The configured kernel: as above, or for KernelKind::kReciprocal its average over b and b's
// reverse (b.dst, b.src).
double kernel_value(const ModelConfig& cfg, const Hyperparameters& h, const LocationPair& a, const LocationPair& b);

struct ExactGp {
  // log p(y | X, theta) with the mean m(x) = h(x)' beta subtracted; -inf if K + sn2 I is not
  // positive definite.
  static double log_marginal(std::span<const Reading> data, const ModelConfig& cfg, const Hyperparameters& h);
  // Posterior mean and latent variance at the query pairs.
  static void predict(std::span<const Reading> data, const ModelConfig& cfg, const Hyperparameters& h,
                      std::span<const LocationPair> query, std::span<double> mean, std::span<double> latent_var);
};

}  // namespace commap::estimation
