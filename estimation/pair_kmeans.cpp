// k-means++ seeding and Lloyd iterations over the scaled location pairs (see pair_kmeans.hpp).
#include "estimation/pair_kmeans.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "common/rng.hpp"

namespace commap::estimation {

// The swap as compile-time indices: this is the O(n M) inner loop of every iteration.
template <bool kSwap>
double PairKMeans::squared_distance(int i, const double* centre) const {
  constexpr int c0 = kSwap ? swap_coord(0) : 0, c1 = kSwap ? swap_coord(1) : 1;
  constexpr int c2 = kSwap ? swap_coord(2) : 2, c3 = kSwap ? swap_coord(3) : 3;
  const double e0 = pts_[c0][i] - centre[0], e1 = pts_[c1][i] - centre[1];
  const double e2 = pts_[c2][i] - centre[2], e3 = pts_[c3][i] - centre[3];
  return e0 * e0 + e1 * e1 + e2 * e2 + e3 * e3;
}

void PairKMeans::run(std::span<const Reading> data, const PairKernel& kernel, int target, int current, MatZ& z) {
  const int n = static_cast<int>(data.size());
  target = std::min(target, n);
  for (int i = 0; i < n; ++i) {
    double x[kInputDim];
    kernel.scale(data[static_cast<std::size_t>(i)].pair, x);
    for (int c = 0; c < kInputDim; ++c) pts_[c][i] = x[c];
  }
  const bool rec = kernel.reciprocal();
  auto d2 = [&](int i, const double* c) {
    return rec ? std::min(squared_distance<false>(i, c), squared_distance<true>(i, c)) : squared_distance<false>(i, c);
  };
  const double inv[kInputDim] = {kernel.inverse_lengthscale(0), kernel.inverse_lengthscale(0),
                                 kernel.inverse_lengthscale(1), kernel.inverse_lengthscale(1)};
  centres_.resize(kInputDim, target);
  auto set_centre = [&](int j, int i) { for (int c = 0; c < kInputDim; ++c) centres_(c, j) = pts_[c][i]; };
  if (current == target) {
    for (int j = 0; j < target; ++j)
      for (int c = 0; c < kInputDim; ++c) centres_(c, j) = z(c, j) * inv[c];
  } else {
    // k-means++: each next centre drawn with probability proportional to the squared distance
    // to the nearest centre so far.
    // The project's splitmix64 (common/rng.hpp): the fit must be reproducible everywhere.
    SplitMix64 rng{0x5eedULL + static_cast<std::uint64_t>(n)};
    set_centre(0, static_cast<int>(rng.next() % static_cast<std::uint64_t>(n)));
    for (int i = 0; i < n; ++i) nearest_[i] = d2(i, centres_.col(0).data());
    for (int j = 1; j < target; ++j) {
      double total = 0.0;
      for (int i = 0; i < n; ++i) total += nearest_[i];
      int pick = static_cast<int>(rng.next() % static_cast<std::uint64_t>(n));
      if (total > 0.0) {
        const double u = rng.uniform() * total;
        double acc = 0.0;
        for (int i = 0; i < n; ++i) {
          acc += nearest_[i];
          if (acc >= u && nearest_[i] > 0.0) { pick = i; break; }
        }
      }
      set_centre(j, pick);
      for (int i = 0; i < n; ++i) nearest_[i] = std::min(nearest_[i], d2(i, centres_.col(j).data()));
    }
  }
  for (int it = 0; it < kIterations; ++it) {
    sums_.setZero(kInputDim + 1, target);
    double far_d = -1.0;
    int far_i = 0;
    for (int i = 0; i < n; ++i) {
      double best = INFINITY;
      int arg = 0;
      bool flip = false;
      for (int q = 0; q < target; ++q) {
        const double d = squared_distance<false>(i, centres_.col(q).data());
        if (d < best) { best = d; arg = q; flip = false; }
        if (rec) {
          const double dr = squared_distance<true>(i, centres_.col(q).data());
          if (dr < best) { best = dr; arg = q; flip = true; }
        }
      }
      for (int c = 0; c < kInputDim; ++c) sums_(c, arg) += pts_[flip ? swap_coord(c) : c][i];
      sums_(kInputDim, arg) += 1.0;
      if (best > far_d) { far_d = best; far_i = i; }
    }
    for (int q = 0; q < target; ++q) {
      if (sums_(kInputDim, q) > 0.0) {
        for (int c = 0; c < kInputDim; ++c) centres_(c, q) = sums_(c, q) / sums_(kInputDim, q);
      } else {
        set_centre(q, far_i);
      }
    }
  }
  z.resize(kInputDim, target);
  for (int j = 0; j < target; ++j)
    for (int c = 0; c < kInputDim; ++c) z(c, j) = centres_(c, j) / inv[c];
}

}  // namespace commap::estimation
