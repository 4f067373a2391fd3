// Features h(x) of the prior mean m(x) = h(x)' beta (see MeanKind): shared by the sparse map,
// the exact reference GP and the tools, so all three use the same mean.
#pragma once

#include <algorithm>
#include <cmath>

#include "estimation/types.hpp"

namespace commap::estimation {

inline void mean_features(const ModelConfig& cfg, const LocationPair& x, double* h) {
  h[0] = 1.0;
  if (cfg.mean == MeanKind::kConstant) return;
  // sqrt rather than std::hypot (distance()): this runs for every predicted pair, and hypot's
  // overflow care costs more than the rest of the mean.
  const double dx = x.src.x - x.dst.x, dy = x.src.y - x.dst.y;
  const double d = std::max(std::sqrt(dx * dx + dy * dy), cfg.d0);
  h[1] = -10.0 * std::log10(d);
  if (cfg.mean == MeanKind::kMapAware) h[2] = -static_cast<double>(std::min<int>(x.walls, cfg.wall_cap));
}

inline double mean_value(const ModelConfig& cfg, const Hyperparameters& hp, const LocationPair& x) {
  double h[3] = {0.0, 0.0, 0.0};
  mean_features(cfg, x, h);
  double m = 0.0;
  for (int i = 0; i < mean_feature_count(cfg.mean); ++i) m += h[i] * hp.beta[i];
  return m;
}

}  // namespace commap::estimation
