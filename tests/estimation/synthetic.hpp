// Synthetic readings for the estimation tests: random pairs in a 40 m x 20 m box, a path-loss
// signal with wall attenuation and a smooth spatial perturbation, plus Gaussian noise; and the
// fixed hyperparameters and nested inducing sets the sparse-map tests share.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "estimation/types.hpp"

namespace commap::estimation::test {

struct SyntheticWorld {
  double p0 = -40.0, slope = 2.3, wall_db = 3.4, noise_sd = 1.0, bump_db = 3.0;
  double width = 40.0, height = 20.0;
  // Walls: vertical lines x = 10, 20, 30 (a segment crossing one counts one wall).
  static std::uint16_t walls(Vec2 a, Vec2 b) {
    int w = 0;
    for (double xw : {10.0, 20.0, 30.0})
      if ((a.x - xw) * (b.x - xw) < 0.0) ++w;
    return static_cast<std::uint16_t>(w);
  }
  double truth(const LocationPair& q) const {
    const double d = std::max(distance(q.src, q.dst), 1.0);
    return p0 - 10.0 * slope * std::log10(d) - wall_db * q.walls +
           bump_db * std::sin(q.src.x / 7.0) * std::cos(q.dst.y / 5.0);
  }
  LocationPair random_pair(std::mt19937_64& rng) const {
    std::uniform_real_distribution<double> ux(0.0, width), uy(0.0, height);
    LocationPair q{{ux(rng), uy(rng)}, {ux(rng), uy(rng)}, 0};
    q.walls = walls(q.src, q.dst);
    return q;
  }
  std::vector<Reading> readings(std::size_t n, std::uint64_t seed, std::uint16_t robot = 1) const {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, noise_sd);
    std::vector<Reading> out;
    out.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      Reading r;
      r.pair = random_pair(rng);
      r.rssi_dbm = truth(r.pair) + noise(rng);
      r.robot = robot;
      r.seq = static_cast<std::uint32_t>(i);
      out.push_back(r);
    }
    return out;
  }
};

// Hyperparameters near what fits of SyntheticWorld readings find, for tests that fix them.
inline Hyperparameters test_hyper() {
  Hyperparameters h;
  h.lengthscale[0] = h.lengthscale[1] = 9.0;
  h.signal_var = 12.0;
  h.noise_var = 1.3;
  h.beta[0] = -41.0;
  h.beta[1] = 2.2;
  h.beta[2] = 3.0;
  return h;
}

// The first m readings' pairs, as inducing pairs (nested as m grows).
inline std::vector<LocationPair> pairs_of(const std::vector<Reading>& d, std::size_t m) {
  std::vector<LocationPair> z;
  for (std::size_t i = 0; i < m && i < d.size(); ++i) z.push_back(d[i].pair);
  return z;
}

}  // namespace commap::estimation::test
