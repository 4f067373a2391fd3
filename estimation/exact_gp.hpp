// The exact GP, O(n^3) time and O(n^2) heap memory: the reference the sparse map is tested
// against. Two forms of the mean: the seed paper's (its Eq. 3, with the standard sign of the
// log-determinant: beta fixed at h.beta) and the map's (beta ~ N(b0, Bp) of model_prior.hpp
// integrated out, written here as the GP with covariance k(x, x') + h(x)' Bp h(x') and mean
// h(x)' b0, Rasmussen & Williams eq. 2.39: a form independent of the sparse map's). Not for the
// control loop (it allocates).
#pragma once

#include <cstdint>
#include <span>

#include "estimation/eigen_config.hpp"
#include "estimation/types.hpp"

namespace commap::estimation {

// k(x, x') = s2 exp(-|dsrc|^2 / (2 ls^2) - |ddst|^2 / (2 ld^2)).
double kernel_value(const Hyperparameters& h, const LocationPair& a, const LocationPair& b);
// The configured kernel: as above, or for KernelKind::kReciprocal its average over b and b's
// reverse (b.dst, b.src).
double kernel_value(const ModelConfig& cfg, const Hyperparameters& h, const LocationPair& a, const LocationPair& b);

enum class BetaMode : std::uint8_t { kFixed, kIntegrated };

struct ExactGp {
  // log p(y | X, theta); -inf if the covariance is not positive definite.
  static double log_marginal(std::span<const Reading> data, const ModelConfig& cfg, const Hyperparameters& h,
                             BetaMode beta = BetaMode::kIntegrated);
  // Posterior mean and latent variance at the query pairs.
  static void predict(std::span<const Reading> data, const ModelConfig& cfg, const Hyperparameters& h,
                      std::span<const LocationPair> query, std::span<double> mean, std::span<double> latent_var,
                      BetaMode beta = BetaMode::kIntegrated);
};

}  // namespace commap::estimation
