// The link probability of a pair from the map's two predictions (a -> b and b -> a), as
// commap-map score and commap-sim's metrics both score it: "is there a link" is the signal at or
// above a threshold both ways.
#pragma once

#include <cmath>
#include <numbers>

namespace commap::tools {

// P(N(mean, var) >= threshold); a step at the mean for a zero (or invalid) variance.
inline double probability_above(double mean, double var, double threshold) {
  const double sd = std::sqrt(var);
  if (!(sd > 0.0)) return mean >= threshold ? 1.0 : 0.0;
  return 0.5 * std::erfc((threshold - mean) / (sd * std::numbers::sqrt2));
}

// The same Gaussian both ways (the reciprocal kernel gives f(a, b) = f(b, a) exactly, the means
// are symmetric): then "both ways" is one event, not two.
inline bool same_prediction(double m1, double v1, double m2, double v2) {
  return std::fabs(m1 - m2) <= 1e-9 * (1.0 + std::fabs(m1)) && std::fabs(v1 - v2) <= 1e-9 * (1.0 + v1);
}

// P(link both ways): the product of the two directions taken as independent (an approximation:
// they correlate), or the one event when the predictions are the same.
inline double link_probability_both_ways(double m1, double v1, double m2, double v2, double threshold) {
  const double p1 = probability_above(m1, v1, threshold);
  if (same_prediction(m1, v1, m2, v2)) return p1;
  return p1 * probability_above(m2, v2, threshold);
}

}  // namespace commap::tools
