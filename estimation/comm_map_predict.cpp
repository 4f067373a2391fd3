// CommMap predictions: tiles of simd::kTile pairs, one kernel tile and one triangular product
// each, so a batch costs M^2 / 2 multiply-adds per variance and no allocation.
#include <algorithm>
#include <cmath>

#include "estimation/comm_map.hpp"
#include "estimation/mean_function.hpp"
#include "estimation/simd_kernels.hpp"

namespace commap::estimation {

// Mean and latent variance of `count` <= kTile pairs. With reversed_second_half the tile holds
// count pairs (a, b) in its first half and their reverses (b, a) in its second half
// (count <= kTile / 2), for the PM utility.
void CommMap::predict_tile(const LocationPair* pairs, int count, bool reversed_second_half, double* mean,
                           double* var) const {
  constexpr int T = simd::kTile;
  alignas(64) double x[kInputDim][T];
  alignas(64) double k[kMaxInducing * T];
  double prior[T], prior_var[T];
  double feat[kMaxMeanFeatures][T];
  const int p = features();
  const PairKernel kern = kernel();
  const int half = T / 2;
  for (int t = 0; t < T; ++t) {
    int src = t;
    bool rev = false;
    if (reversed_second_half) { src = t < half ? t : t - half; rev = t >= half; }
    if (src >= count) src = 0;  // padding; results discarded
    const LocationPair& q = pairs[src];
    const LocationPair qq = rev ? LocationPair{q.dst, q.src, q.walls} : q;
    double xt[kInputDim];
    kern.scale(qq, xt);
    for (int c = 0; c < kInputDim; ++c) x[c][t] = xt[c];
    double h[kMaxMeanFeatures];
    mean_features(config_, qq, h);
    prior[t] = 0.0;
    for (int u = 0; u < p; ++u) { feat[u][t] = h[u]; prior[t] += h[u] * hyper_.beta[u]; }
    prior_var[t] = hyper_.signal_var * kern.diag(xt);
  }
  if (!posterior_ready_) {  // no posterior (never fitted, or a failed fit): the prior, beta's included
    for (int t = 0; t < T; ++t) {
      double hb = 0.0;
      for (int u = 0; u < p; ++u) hb += feat[u][t] * feat[u][t] * beta_prior_var_[u];
      mean[t] = prior[t];
      var[t] = prior_var[t] + hb;
    }
    return;
  }
  kern.tile(zs_p_, {x[0], x[1], x[2], x[3]}, k);
  // One pass over the tile: |R k|^2, alpha . k and beta's rows g_u . k (dots_p_).
  double sq[T], dots[(1 + kMaxMeanFeatures) * T];
  simd::kernels().tri_sqnorm_dot(s_.data(), m_, dots_p_, 1 + p, k, m_, sq, dots);
  // beta's share: |La^-1 h - g k|^2 (vfe.hpp), P <= 3 dot products per pair.
  double vb[kMaxMeanFeatures][T];
  for (int u = 0; u < p; ++u) {
    for (int t = 0; t < T; ++t) {
      double a = 0.0;
      for (int w = 0; w <= u; ++w) a += mean_post_.a_inv_l(u, w) * feat[w][t];
      vb[u][t] = a - dots[(1 + u) * T + t];
    }
  }
  for (int t = 0; t < T; ++t) {
    double extra = 0.0;
    for (int u = 0; u < p; ++u) extra += vb[u][t] * vb[u][t];
    mean[t] = prior[t] + dots[t];
    var[t] = std::max(prior_var[t] - sq[t], 0.0) + extra;
  }
}

Prediction CommMap::predict(const LocationPair& x) const {
  double mean[simd::kTile], var[simd::kTile];
  predict_tile(&x, 1, false, mean, var);
  if (local_.ready()) {
    double lm, lv;
    local_.predict(x, lm, lv);
    mean[0] += lm;
    var[0] = combined_var(var[0], lv);
  }
  double om, ov;
  offsets_at(x, om, ov);
  return {mean[0] + om, var[0] + ov};
}

void CommMap::predict(std::span<const LocationPair> pairs, std::span<double> mean, std::span<double> latent_var) const {
  constexpr int T = simd::kTile;
  double mt[T], vt[T];
  const std::size_t n = std::min({pairs.size(), mean.size(), latent_var.size()});
  for (std::size_t i = 0; i < n; i += T) {
    const int cnt = static_cast<int>(std::min<std::size_t>(T, n - i));
    predict_tile(pairs.data() + i, cnt, false, mt, vt);
    for (int t = 0; t < cnt; ++t) {
      const std::size_t j = i + static_cast<std::size_t>(t);
      double lm = 0.0, lv = 0.0;
      if (local_.ready()) {
        local_.predict(pairs[j], lm, lv);
        vt[t] = combined_var(vt[t], lv);
      }
      double om, ov;
      offsets_at(pairs[j], om, ov);
      mean[j] = mt[t] + lm + om;
      latent_var[j] = vt[t] + ov;
    }
  }
}

void CommMap::pm_utility(std::span<const LocationPair> pairs, std::span<double> utility) const {
  constexpr int H = simd::kTile / 2;
  double mt[simd::kTile], vt[simd::kTile];
  const std::size_t n = std::min(pairs.size(), utility.size());
  if (reciprocal() && posterior_ready_) {
    // Both directions have the same posterior under the reciprocal kernel (its mean too, since
    // the mean features depend only on distance and walls): one variance per pair, doubled.
    constexpr int T = simd::kTile;
    for (std::size_t i = 0; i < n; i += T) {
      const int cnt = static_cast<int>(std::min<std::size_t>(T, n - i));
      predict_tile(pairs.data() + i, cnt, false, mt, vt);
      for (int t = 0; t < cnt; ++t) utility[i + static_cast<std::size_t>(t)] = 2.0 * vt[t];
    }
  } else {
    for (std::size_t i = 0; i < n; i += H) {
      const int cnt = static_cast<int>(std::min<std::size_t>(H, n - i));
      predict_tile(pairs.data() + i, cnt, true, mt, vt);
      for (int t = 0; t < cnt; ++t) utility[i + static_cast<std::size_t>(t)] = vt[t] + vt[t + H];
    }
  }
  // The wall offsets' variance, as predict() adds it (both directions cross the same pieces):
  // a pair through a piece no reading has crossed keeps that piece's prior tau^2, so it is
  // worth driving to (README.md, "Wall pieces").
  if (posterior_ready_ && pieces_ != nullptr && offsets_.has_variance()) {
    for (std::size_t i = 0; i < n; ++i) {
      double om, ov;
      offsets_at(pairs[i], om, ov);
      utility[i] += 2.0 * ov;
    }
  }
}

double CommMap::link_probability(const LocationPair& x, double threshold_dbm, bool with_noise) const {
  const Prediction p = predict(x);
  const double v = p.latent_var + (with_noise ? hyper_.noise_var : 0.0);
  if (v <= 0.0) return p.mean_dbm >= threshold_dbm ? 1.0 : 0.0;
  const double z = (p.mean_dbm - threshold_dbm) / std::sqrt(v);
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

}  // namespace commap::estimation
