// Per-wall-piece offsets (wall_offsets.hpp): the crossings of every reading, a ridge solved by
// preconditioned conjugate gradient on the sparse normal equations, tau^2 chosen by
// cross-validation.
#include "estimation/wall_offsets.hpp"

#include "estimation/model_prior.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace commap::estimation {
namespace {

// CG stops when the residual norm falls below this fraction of the right-hand side's.
constexpr double kTolerance = 1e-8;

int fold_of(std::size_t i) { return static_cast<int>(i % WallOffsets::kFolds); }

// A hash of a pair (its coordinates' bit patterns and wall count): whether the reading at an
// index is the one whose crossings are cached there.
std::uint64_t pair_key(const LocationPair& q) {
  const double c[5] = {q.src.x, q.src.y, q.dst.x, q.dst.y, static_cast<double>(q.walls)};
  std::uint64_t h = 0x9e3779b97f4a7c15ULL;
  for (double v : c) {
    std::uint64_t b = 0;
    std::memcpy(&b, &v, sizeof b);
    h ^= b + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    h *= 0xff51afd7ed558ccdULL;
  }
  return h;
}

}  // namespace

template <class Use>
int WallOffsets::solve(double lambda, Use use, const double* x0) {
  const int np = pieces_;
  // b = X'r and the diagonal of X'X over the readings in use.
  for (int p = 0; p < np; ++p) { b_[p] = 0.0; d_use_[p] = 0.0; w_[p] = x0 != nullptr ? x0[p] : 0.0; }
  for (std::size_t i = 0; i < n_; ++i) {
    if (!use(i)) continue;
    for (int k = 0; k < ncross_[i]; ++k) {
      b_[cross_[i][k]] += res_[i];
      d_use_[cross_[i][k]] += 1.0;  // (sum over entries of x_ip)^2 differs for repeats: see below
    }
  }
  // The exact diagonal counts a piece crossed twice by one reading as 4, not 2.
  for (std::size_t i = 0; i < n_; ++i) {
    if (!use(i)) continue;
    for (int k = 0; k < ncross_[i]; ++k)
      for (int j = 0; j < k; ++j)
        if (cross_[i][j] == cross_[i][k]) d_use_[cross_[i][k]] += 2.0;
  }
  auto apply = [&](const double* v, double* out) {  // out = (X'X + lambda I) v
    for (std::size_t i = 0; i < n_; ++i) {
      double s = 0.0;
      if (use(i))
        for (int k = 0; k < ncross_[i]; ++k) s += v[cross_[i][k]];
      xv_[i] = s;
    }
    for (int p = 0; p < np; ++p) out[p] = lambda * v[p];
    for (std::size_t i = 0; i < n_; ++i) {
      if (xv_[i] == 0.0) continue;
      for (int k = 0; k < ncross_[i]; ++k) out[cross_[i][k]] += xv_[i];
    }
  };
  double bnorm = 0.0;
  for (int p = 0; p < np; ++p) bnorm += b_[p] * b_[p];
  if (!(bnorm > 0.0)) {
    for (int p = 0; p < np; ++p) w_[p] = 0.0;
    return 0;
  }
  // r = b - A w (w the start), checked against the same tolerance before any step.
  apply(w_, ap_);
  double rr0 = 0.0;
  for (int p = 0; p < np; ++p) {
    r_[p] = b_[p] - ap_[p];
    rr0 += r_[p] * r_[p];
  }
  if (rr0 <= kTolerance * kTolerance * bnorm) return 0;
  double rz = 0.0;
  for (int p = 0; p < np; ++p) {
    z_[p] = r_[p] / (d_use_[p] + lambda);
    p_[p] = z_[p];
    rz += r_[p] * z_[p];
  }
  int it = 0;
  for (; it < kMaxIterations; ++it) {
    apply(p_, ap_);
    double pap = 0.0;
    for (int p = 0; p < np; ++p) pap += p_[p] * ap_[p];
    if (!(pap > 0.0)) break;
    const double alpha = rz / pap;
    double rr = 0.0;
    for (int p = 0; p < np; ++p) {
      w_[p] += alpha * p_[p];
      r_[p] -= alpha * ap_[p];
      rr += r_[p] * r_[p];
    }
    if (rr <= kTolerance * kTolerance * bnorm) { ++it; break; }
    double rz_new = 0.0;
    for (int p = 0; p < np; ++p) {
      z_[p] = r_[p] / (d_use_[p] + lambda);
      rz_new += r_[p] * z_[p];
    }
    const double beta = rz_new / rz;
    rz = rz_new;
    for (int p = 0; p < np; ++p) p_[p] = z_[p] + beta * p_[p];
  }
  return it;
}

void WallOffsets::out_of_fold_sums(double tau2, const double* x0) {
  for (int f = 0; f < kFolds; ++f) {
    total_iterations_ += solve(noise_var_ / tau2, [f](std::size_t i) { return fold_of(i) != f; }, x0);
    for (std::size_t i = static_cast<std::size_t>(f); i < n_; i += kFolds) oof_[i] = fitted(i);
  }
}

void WallOffsets::build(std::span<const Reading> readings, const double* residual, const WallPieceLookup& lookup,
                        double noise_var, int max_crossed, Tau2 tau2) {
  const bool keep = tau2 == Tau2::kKeep && chosen_;
  if (!keep) chosen_ = false;  // until this build chooses
  ready_ = false;
  tau2_ = 0.0;
  pieces_ = 0;
  iterations_ = 0;
  total_iterations_ = 0;
  walked_ = 0;
  n_ = std::min(readings.size(), ReadingStore::kCapacity);
  noise_var_ = noise_var > 0.0 ? noise_var : 1.0;
  const int cap = std::clamp(max_crossed, 0, kMaxCrossed);
  var_tau2_ = kWallPiecePriorVar;  // until the crossings are counted below
  // Only a kKeep build reuses crossings: a kChoose build (a full fit, a new lookup) walks every
  // segment, so a lookup replaced by another at the same address is never mistaken for it.
  const bool cache = keep && cached_lookup_ == &lookup && cached_cap_ == cap;
  std::size_t crossing = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    const std::uint64_t key = pair_key(readings[i].pair);
    if (!(cache && i < cached_n_ && key_[i] == key)) {
      std::uint16_t buf[kMaxCrossed];
      const int got = cap > 0 ? std::clamp(lookup.crossed(readings[i].pair, std::span<std::uint16_t>(buf, cap)), 0, cap) : 0;
      int k = 0;
      for (int j = 0; j < got; ++j) {
        if (buf[j] >= kMaxPieces) continue;  // beyond the fixed capacity, or off the map: no offset
        cross_[i][k++] = buf[j];
      }
      ncross_[i] = static_cast<std::uint8_t>(k);
      key_[i] = key;
      ++walked_;
    }
    for (int k = 0; k < ncross_[i]; ++k) pieces_ = std::max(pieces_, cross_[i][k] + 1);
    res_[i] = residual[i];
    crossing += ncross_[i] > 0 ? 1 : 0;
  }
  cached_lookup_ = &lookup;
  cached_cap_ = cap;
  cached_n_ = n_;
  for (int p = 0; p < pieces_; ++p) diag_[p] = 0.0;
  for (std::size_t i = 0; i < n_; ++i)
    for (int k = 0; k < ncross_[i]; ++k) {
      diag_[cross_[i][k]] += 1.0;
      for (int j = 0; j < k; ++j)
        if (cross_[i][j] == cross_[i][k]) diag_[cross_[i][k]] += 2.0;
    }
  // The variance's tau^2 at the end of this build, whatever it returns with.
  struct SetVarTau2 {
    WallOffsets& w;
    ~SetVarTau2() {
      const double seen = static_cast<double>(w.pieces_crossed());
      const double chosen = w.ready_ ? w.tau2_ : 0.0;
      w.var_tau2_ = (kWallPiecePriorWeight * kWallPiecePriorVar + seen * chosen) / (kWallPiecePriorWeight + seen);
    }
  } set_var_tau2{*this};
  if (crossing == 0 || pieces_ == 0) return;
  if (keep && chosen_tau2_ == 0.0) return;  // the choice was no offsets: it stays so until the next kChoose
  if (keep) {  // the previous choice, warm-started: the out-of-fold sums at it, then the fit on all
    // w_all_ holds the last fit on all readings at this tau^2 (a piece it did not cover may
    // hold an older build's value: only the start of the iteration, not its answer).
    tau2_ = chosen_tau2_;
    out_of_fold_sums(tau2_, w_all_);
    std::copy(oof_, oof_ + n_, oof_best_);
    iterations_ = solve(noise_var_ / tau2_, [](std::size_t) { return true; }, w_all_);
    total_iterations_ += iterations_;
    std::copy(w_, w_ + pieces_, w_all_);
    ready_ = true;
    return;
  }
  // tau^2 by the squared error of the offsets fitted without each fold on that fold
  // (kTau2[0] = 0: no offsets, the residual itself).
  int best = 0;
  for (int t = 0; t < kNumTau2; ++t) {
    if (kTau2[t] > 0.0) {
      out_of_fold_sums(kTau2[t], nullptr);
    } else {
      for (std::size_t i = 0; i < n_; ++i) oof_[i] = 0.0;
    }
    double sse = 0.0;
    for (std::size_t i = 0; i < n_; ++i) sse += (res_[i] - oof_[i]) * (res_[i] - oof_[i]);
    sse_[t] = sse;
    if (t == 0 || sse < sse_[best]) {
      best = t;
      std::copy(oof_, oof_ + n_, oof_best_);
    }
  }
  chosen_ = true;
  chosen_tau2_ = kTau2[best];
  if (best == 0) return;  // the offsets do not predict unseen readings: none
  tau2_ = kTau2[best];
  iterations_ = solve(noise_var_ / tau2_, [](std::size_t) { return true; }, nullptr);
  total_iterations_ += iterations_;
  std::copy(w_, w_ + pieces_, w_all_);
  ready_ = true;
}

double WallOffsets::fitted(std::size_t i) const {
  if (i >= n_) return 0.0;
  double s = 0.0;
  for (int k = 0; k < ncross_[i]; ++k) s += w_[cross_[i][k]];
  return s;
}

double WallOffsets::offset_var(int piece) const {
  if (!(var_tau2_ > 0.0) || piece < 0 || piece >= kMaxPieces) return 0.0;
  const double d = piece < pieces_ ? diag_[piece] : 0.0;
  // The posterior precision of the offset alone: its prior's and its crossings'.
  return 1.0 / (1.0 / var_tau2_ + d / noise_var_);
}

void WallOffsets::predict(const LocationPair& q, const WallPieceLookup& lookup, int max_crossed, double& mean,
                          double& var) const {
  mean = 0.0;
  var = 0.0;
  if (!has_variance()) return;
  const int cap = std::clamp(max_crossed, 0, kMaxCrossed);
  if (cap == 0) return;
  std::uint16_t buf[kMaxCrossed];
  const int got = std::clamp(lookup.crossed(q, std::span<std::uint16_t>(buf, cap)), 0, cap);
  // A piece crossed c times contributes c w and c^2 var(w).
  for (int j = 0; j < got; ++j) {
    const int p = buf[j];
    if (p >= kMaxPieces) continue;
    int before = 0, count = 0;
    for (int k = 0; k < got; ++k) {
      if (buf[k] != buf[j]) continue;
      ++count;
      if (k < j) ++before;
    }
    if (before > 0) continue;  // counted at its first entry
    mean += ready_ && p < pieces_ ? count * w_[p] : 0.0;
    var += count * count * offset_var(p);
  }
}

}  // namespace commap::estimation
