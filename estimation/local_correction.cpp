// The local exact correction (local_correction.hpp): a grid over the pairs' midpoints, k-nearest
// search in the pair space and an exact GP solve per query, and the leave-one-out choice of its
// hyperparameters.
//
// A pair x = (a, b) is kept as its midpoint m = (a + b) / 2 and half-difference h = (b - a) / 2:
// |x - x'|^2 = 2 |m - m'|^2 + 2 |h - h'|^2, and the reversed pair (b, a) is (m, -h). So the
// distance to the nearer orientation is 2 |m - m'|^2 + 2 min(|h - h'|^2, |h + h'|^2), and pairs
// within r of a query have midpoints within r / sqrt(2) of its midpoint: a 2-D grid on the
// midpoints indexes the 4-D symmetric space.
#include "estimation/local_correction.hpp"

#include <algorithm>
#include <cmath>

#include "common/rng.hpp"

namespace commap::estimation {
namespace {

// The hyperparameter grid the leave-one-out search tries: lengthscales (m) and noise-to-signal
// ratios. Lengthscales from 1 m (room furniture) to 10 m (beyond which the sparse map resolves
// the structure itself); ratios from nearly noiseless to nearly pure noise.
constexpr double kLengths[] = {1.0, 1.6, 2.5, 4.0, 6.3, 10.0};
constexpr double kRatios[] = {0.05, 0.2, 0.8, 3.0, 12.0, 40.0};
constexpr int kNumLengths = sizeof(kLengths) / sizeof(kLengths[0]);
constexpr int kNumRatios = sizeof(kRatios) / sizeof(kRatios[0]);
constexpr int K = LocalCorrection::kNeighbours;
// The low bits of a held-out candidate hold its index in the readings (kCapacity < 2^32), the
// high ones its id's hash.
constexpr std::uint64_t kIndexBits = 0xffffffffu;
static_assert(ReadingStore::kCapacity <= kIndexBits);

void to_mh(const LocationPair& p, double out[4]) {
  out[0] = 0.5 * (p.src.x + p.dst.x);
  out[1] = 0.5 * (p.src.y + p.dst.y);
  out[2] = 0.5 * (p.dst.x - p.src.x);
  out[3] = 0.5 * (p.dst.y - p.src.y);
}

// Squared distances to x' and to its reverse.
inline void dist2(const double a[4], const double b[4], double& d_same, double& d_swap) {
  const double dm = (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]);
  const double dh = (a[2] - b[2]) * (a[2] - b[2]) + (a[3] - b[3]) * (a[3] - b[3]);
  const double ds = (a[2] + b[2]) * (a[2] + b[2]) + (a[3] + b[3]) * (a[3] + b[3]);
  d_same = 2.0 * (dm + dh);
  d_swap = 2.0 * (dm + ds);
}

// Exact GP predictions from the unit-variance blocks (fill()) under R noise ratios rho at once:
// the latent mean and variance with unit signal variance. R Choleskys of a + rho_r I run in
// lockstep, the ratio innermost, so that the compiler keeps the R lanes in vector registers;
// the leave-one-out solves its grid's six ratios in one call, a prediction its one (R = 1).
// ok[r] is false where a + rho_r I is not positive definite (mean 0, variance 1 there).
template <int R>
void solve_ratios(const double* a_unit, const double* ks_unit, const double* res, int k, const double* rho,
                  double* mean, double* var, bool* ok) {
  for (int r = 0; r < R; ++r) { mean[r] = 0.0; var[r] = 1.0; ok[r] = true; }
  if (k == 0) return;
  double l[K * K][R], b1[K][R], b2[K][R];
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j < i; ++j)
      for (int r = 0; r < R; ++r) l[i * K + j][r] = a_unit[i * K + j];
    for (int r = 0; r < R; ++r) {
      l[i * K + i][r] = 1.0 + rho[r];
      b1[i][r] = ks_unit[i];
      b2[i][r] = res[i];
    }
  }
  for (int j = 0; j < k; ++j) {
    double d[R];
    for (int r = 0; r < R; ++r) d[r] = l[j * K + j][r];
    for (int p = 0; p < j; ++p)
      for (int r = 0; r < R; ++r) d[r] -= l[j * K + p][r] * l[j * K + p][r];
    for (int r = 0; r < R; ++r) {
      if (!(d[r] > 0.0)) { ok[r] = false; d[r] = 1.0; }  // a failed lane goes on harmlessly
      d[r] = std::sqrt(d[r]);
      l[j * K + j][r] = d[r];
    }
    for (int i = j + 1; i < k; ++i) {
      double s[R];
      for (int r = 0; r < R; ++r) s[r] = l[i * K + j][r];
      for (int p = 0; p < j; ++p)
        for (int r = 0; r < R; ++r) s[r] -= l[i * K + p][r] * l[j * K + p][r];
      for (int r = 0; r < R; ++r) l[i * K + j][r] = s[r] / d[r];
    }
  }
  for (int i = 0; i < k; ++i) {  // forward() on both right-hand sides
    double s1[R], s2[R];
    for (int r = 0; r < R; ++r) { s1[r] = b1[i][r]; s2[r] = b2[i][r]; }
    for (int p = 0; p < i; ++p)
      for (int r = 0; r < R; ++r) {
        s1[r] -= l[i * K + p][r] * b1[p][r];
        s2[r] -= l[i * K + p][r] * b2[p][r];
      }
    for (int r = 0; r < R; ++r) {
      b1[i][r] = s1[r] / l[i * K + i][r];
      b2[i][r] = s2[r] / l[i * K + i][r];
    }
  }
  double m[R] = {}, q[R] = {};
  for (int i = 0; i < k; ++i)
    for (int r = 0; r < R; ++r) { m[r] += b1[i][r] * b2[i][r]; q[r] += b1[i][r] * b1[i][r]; }
  for (int r = 0; r < R; ++r) {
    if (!ok[r]) { mean[r] = 0.0; var[r] = 1.0; continue; }
    mean[r] = m[r];
    var[r] = std::max(1.0 - q[r], 0.0);
  }
}

}  // namespace

double LocalCorrection::kern(const double a[4], const double b[4], double inv2l2) const {
  double d_same, d_swap;
  dist2(a, b, d_same, d_swap);
  if (!symmetric_) return std::exp(-d_same * inv2l2);
  // The reciprocal form normalised to unit variance: (k(x, x') + k(x, swap x')) / 2 over
  // sqrt of the same at (x, x) and (x', x'), whose swap distance is 8 |h|^2.
  const double raw = 0.5 * (std::exp(-d_same * inv2l2) + std::exp(-d_swap * inv2l2));
  const double na = 0.5 * (1.0 + std::exp(-8.0 * (a[2] * a[2] + a[3] * a[3]) * inv2l2));
  const double nb = 0.5 * (1.0 + std::exp(-8.0 * (b[2] * b[2] + b[3] * b[3]) * inv2l2));
  return raw / std::sqrt(na * nb);
}

int LocalCorrection::cell_of(double mx, double my) const {
  const int cx = std::clamp(static_cast<int>((mx - x0_) / cell_), 0, nx_ - 1);
  const int cy = std::clamp(static_cast<int>((my - y0_) / cell_), 0, ny_ - 1);
  return cy * nx_ + cx;
}

int LocalCorrection::neighbours(const double q[4], double radius, std::size_t exclude, std::uint32_t* idx,
                                double* d2) const {
  int count = 0;
  const double r2 = radius * radius;
  const int cx = std::clamp(static_cast<int>((q[0] - x0_) / cell_), 0, nx_ - 1);
  const int cy = std::clamp(static_cast<int>((q[1] - y0_) / cell_), 0, ny_ - 1);
  // Midpoints within radius / sqrt(2): at most this many rings of cells.
  const int max_ring = std::min(static_cast<int>(radius / (std::sqrt(2.0) * cell_)) + 1, std::max(nx_, ny_));
  for (int ring = 0; ring <= max_ring; ++ring) {
    // Every point of a cell in this ring is at least (ring - 1) cells from the query's midpoint.
    if (ring >= 2) {
      const double dm = (ring - 1) * cell_;
      const double lower = 2.0 * dm * dm;
      if (lower > r2 || (count == K && lower > d2[K - 1])) break;
    }
    for (int y = cy - ring; y <= cy + ring; ++y) {
      if (y < 0 || y >= ny_) continue;
      const bool edge_row = (y == cy - ring || y == cy + ring);
      for (int x = cx - ring; x <= cx + ring; x += (edge_row || ring == 0) ? 1 : 2 * ring) {
        if (x < 0 || x >= nx_) continue;
        const int c = y * nx_ + x;
        for (std::uint32_t i = cell_start_[c]; i < cell_start_[c + 1]; ++i) {
          if (i == exclude) continue;
          double ds, dw;
          dist2(q, pts_[i], ds, dw);
          const double d = symmetric_ ? std::min(ds, dw) : ds;
          if (d > r2 || (count == K && d >= d2[K - 1])) continue;
          int pos = count < K ? count++ : K - 1;
          while (pos > 0 && d2[pos - 1] > d) { d2[pos] = d2[pos - 1]; idx[pos] = idx[pos - 1]; --pos; }
          d2[pos] = d;
          idx[pos] = i;
        }
      }
    }
  }
  return count;
}

void LocalCorrection::fill(const double q[4], const std::uint32_t* idx, int k, double inv2l2, double* a,
                           double* ks) const {
  if (!symmetric_) {
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j < i; ++j) a[i * K + j] = kern(pts_[idx[i]], pts_[idx[j]], inv2l2);
      a[i * K + i] = 1.0;
      ks[i] = kern(q, pts_[idx[i]], inv2l2);
    }
    return;
  }
  // kern() with each point's normaliser computed once instead of once per pair: two
  // exponentials per entry instead of four and a square root (the block is most of a
  // prediction's cost).
  auto norm = [inv2l2](const double* p) {
    return 1.0 / std::sqrt(0.5 * (1.0 + std::exp(-8.0 * (p[2] * p[2] + p[3] * p[3]) * inv2l2)));
  };
  double nrm[K];
  for (int i = 0; i < k; ++i) nrm[i] = norm(pts_[idx[i]]);
  const double nq = norm(q);
  for (int i = 0; i < k; ++i) {
    const double* pi = pts_[idx[i]];
    for (int j = 0; j < i; ++j) {
      double d_same, d_swap;
      dist2(pi, pts_[idx[j]], d_same, d_swap);
      a[i * K + j] = 0.5 * (std::exp(-d_same * inv2l2) + std::exp(-d_swap * inv2l2)) * nrm[i] * nrm[j];
    }
    a[i * K + i] = 1.0;
    double d_same, d_swap;
    dist2(q, pi, d_same, d_swap);
    ks[i] = 0.5 * (std::exp(-d_same * inv2l2) + std::exp(-d_swap * inv2l2)) * nrm[i] * nq;
  }
}

void LocalCorrection::build(std::span<const Reading> readings, const double* residual, bool symmetric) {
  ready_ = false;
  symmetric_ = symmetric;
  held_count_ = 0;
  n_ = std::min(readings.size(), ReadingStore::kCapacity);
  if (n_ < 2) return;
  // The grid: about 4 readings a cell, at most kMaxCells cells.
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (std::size_t i = 0; i < n_; ++i) {
    double p[4];
    to_mh(readings[i].pair, p);
    for (int g = 0; g < 2; ++g) { lo[g] = std::min(lo[g], p[g]); hi[g] = std::max(hi[g], p[g]); }
  }
  const double w = std::max(hi[0] - lo[0], 1e-3), h = std::max(hi[1] - lo[1], 1e-3);
  cell_ = std::max({std::sqrt(w * h * 4.0 / static_cast<double>(n_)), std::sqrt(w * h / (0.9 * kMaxCells)), 0.05});
  x0_ = lo[0];
  y0_ = lo[1];
  nx_ = std::min(static_cast<int>(w / cell_) + 1, kMaxCells);
  ny_ = std::max(1, std::min(static_cast<int>(h / cell_) + 1, kMaxCells / nx_));
  // Counting sort by cell: counts, prefix sums, then each reading into its slot.
  const int cells = nx_ * ny_;
  for (int c = 0; c <= cells; ++c) cell_start_[c] = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    double p[4];
    to_mh(readings[i].pair, p);
    order_tmp_[i] = static_cast<std::uint32_t>(cell_of(p[0], p[1]));
    ++cell_start_[order_tmp_[i] + 1];
  }
  for (int c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  // cell_start_[c] is now the first slot of cell c; fill with a moving cursor kept in
  // order_tmp_ (each reading's cell is replaced by its slot).
  for (std::size_t i = 0; i < n_; ++i) {
    const std::uint32_t c = order_tmp_[i];
    order_tmp_[i] = cell_start_[c]++;
  }
  for (int c = cells; c > 0; --c) cell_start_[c] = cell_start_[c - 1];
  cell_start_[0] = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    const std::uint32_t slot = order_tmp_[i];
    to_mh(readings[i].pair, pts_[slot]);
    res_[slot] = residual[i];
  }

  // Leave-one-out over a subsample: for each grid point (lengthscale, ratio), the predictive
  // density of each held-out residual from its neighbours with unit signal variance; the signal
  // variance then has a closed form (the mean of e^2 / u) and the score is the log density at it.
  // loo() adds each point's sums at nl lengthscales x nr ratios into e2u, logu (row-major).
  // The held-out readings: the kSubsample whose ids hash lowest, a function of the ids alone.
  // A refit with a few more readings then holds out nearly the same ones, so its choice follows
  // the data, not a new sample: held out by their place in the grid's order, the whole sample
  // changed with every reading, and the merged map's mean std jumped between 3.7 and 5.9 dB
  // from one 30 s refit to the next (README.md, "Local correction").
  // A max-heap of the lowest hashes so far, in fixed memory.
  const std::size_t s_count = std::min<std::size_t>(n_, kSubsample);
  std::size_t in_heap = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    const std::uint64_t v = (splitmix64_mix(reading_key(readings[i].robot, readings[i].seq)) & ~kIndexBits) | i;
    if (in_heap < s_count) {
      held_[in_heap++] = v;
      std::push_heap(held_, held_ + in_heap);
    } else if (v < held_[0]) {
      std::pop_heap(held_, held_ + in_heap);
      held_[in_heap - 1] = v;
      std::push_heap(held_, held_ + in_heap);
    }
  }
  std::sort_heap(held_, held_ + s_count);  // summed in the ids' order, whatever the readings' order
  for (std::size_t s = 0; s < s_count; ++s) {
    const std::size_t i = static_cast<std::size_t>(held_[s] & kIndexBits);
    held_keys_[s] = reading_key(readings[i].robot, readings[i].seq);
    held_[s] = order_tmp_[i];  // the reading's slot in the grid's order
  }
  held_count_ = s_count;
  const auto loo = [&](const double* lengths, int nl, const double* ratios, int nr, double* e2u, double* logu,
                       bool* failed) {
    const double max_radius = kSearchLengthscales * lengths[nl - 1];
    for (std::size_t s = 0; s < s_count; ++s) {
      const std::size_t i = static_cast<std::size_t>(held_[s]);
      std::uint32_t idx[K];
      double d2[K];
      const int all = neighbours(pts_[i], max_radius, i, idx, d2);
      // Leave one place out: the held-out reading's repeats (within kDuplicateRadius) are not its
      // neighbours, as a query has none. With them, the leave-one-out would fit the field to
      // repeats at distance 0, which tell signal from noise only at the stored places.
      int first = 0;
      while (first < all && d2[first] <= kDuplicateRadius * kDuplicateRadius) ++first;
      const std::uint32_t* nb = idx + first;
      const int found = all - first;
      for (int li = 0; li < nl; ++li) {
        const double l = lengths[li], inv2l2 = 0.5 / (l * l);
        const double r2 = kSearchLengthscales * l * kSearchLengthscales * l;
        int k = 0;
        while (k < found && d2[first + k] <= r2) ++k;
        double a[K * K] = {}, ks[K] = {}, r[K];
        fill(pts_[i], nb, k, inv2l2, a, ks);  // once per lengthscale, for every ratio
        for (int j = 0; j < k; ++j) r[j] = res_[nb[j]];
        // All the ratios in one lockstep solve (solve_ratios): the grid's six, or the
        // refinement's one or two; lanes past nr repeat the last ratio and are dropped.
        constexpr int R = kNumRatios;
        double rho[R], mus[R], vs[R];
        bool ok[R];
        for (int ri = 0; ri < R; ++ri) rho[ri] = ratios[std::min(ri, nr - 1)];
        if (nr <= 2)
          solve_ratios<2>(a, ks, r, k, rho, mus, vs, ok);
        else
          solve_ratios<R>(a, ks, r, k, rho, mus, vs, ok);
        for (int ri = 0; ri < nr; ++ri) {
          if (!ok[ri]) { failed[li * nr + ri] = true; continue; }
          const double u = vs[ri] + ratios[ri], e = res_[i] - mus[ri];
          e2u[li * nr + ri] += e * e / u;
          logu[li * nr + ri] += std::log(u);
        }
      }
    }
  };
  const double sn = static_cast<double>(s_count);
  const auto score = [sn](double e2u, double logu) { return -0.5 * (sn * std::log(e2u / sn) + logu + sn); };
  double sum_e2u[kNumLengths * kNumRatios] = {}, sum_logu[kNumLengths * kNumRatios] = {};
  bool failed[kNumLengths * kNumRatios] = {};
  loo(kLengths, kNumLengths, kRatios, kNumRatios, sum_e2u, sum_logu, failed);
  double best = -INFINITY;
  // From the most noise to the least: where no neighbour is near (short lengthscales, sparse
  // readings) every ratio scores the same, as the data cannot tell noise from signal there; a
  // grid point that calls more of the residual signal must then win by kTieMargin nats, or the
  // reading noise would count as signal variance and every interval would widen by it.
  constexpr double kTieMargin = 1.0;
  int best_l = -1, best_r = -1;
  for (int ri = kNumRatios - 1; ri >= 0; --ri)
    for (int li = 0; li < kNumLengths; ++li) {
      const int g = li * kNumRatios + ri;
      if (failed[g] || !(sum_e2u[g] > 0.0)) continue;
      const double sc = score(sum_e2u[g], sum_logu[g]);
      if (sc > best + (std::isfinite(best) ? kTieMargin : 0.0)) {
        best = sc;
        best_l = li;
        best_r = ri;
        hyper_.lengthscale = kLengths[li];
        hyper_.signal_var = sum_e2u[g] / sn;
        hyper_.noise_var = hyper_.signal_var * kRatios[ri];
      }
    }
  // The grid's ratios are a factor of 4 apart, and the signal variance a query far from the
  // readings gets is its prior: on the realistic office missions the choice flipped between 0.2
  // and 0.8 from one set of readings to the next (signal variance 18-25 against 6 dB^2, mean std
  // 4.6-5.0 against 3.2-3.5 dB; README.md, "Local correction"). The ratios halfway (in the log)
  // to the chosen one's neighbours, at its lengthscale, are tried under the same rule: one more
  // pass at one lengthscale, not a grid twice as fine.
  if (best_l >= 0) {
    // The candidates from the most noise to the least: halfway up, the grid's own (whose sums
    // the grid pass has), halfway down; only the new ones need a pass.
    double ratios[3], e2u[3] = {}, logu[3] = {}, fresh[2];
    bool bad[3] = {};
    int nr = 0, nf = 0, fresh_at[2];
    const auto halfway = [&](int other) {
      fresh_at[nf] = nr;
      fresh[nf++] = ratios[nr++] = std::sqrt(kRatios[best_r] * kRatios[other]);
    };
    if (best_r + 1 < kNumRatios) halfway(best_r + 1);
    e2u[nr] = sum_e2u[best_l * kNumRatios + best_r];
    logu[nr] = sum_logu[best_l * kNumRatios + best_r];
    ratios[nr++] = kRatios[best_r];
    if (best_r > 0) halfway(best_r - 1);
    double fe[2] = {}, fl[2] = {};
    bool fb[2] = {};
    loo(&kLengths[best_l], 1, fresh, nf, fe, fl, fb);
    for (int j = 0; j < nf; ++j) {
      e2u[fresh_at[j]] = fe[j];
      logu[fresh_at[j]] = fl[j];
      bad[fresh_at[j]] = fb[j];
    }
    double fine_best = -INFINITY;
    for (int r = 0; r < nr; ++r) {  // under the same tie rule as the grid
      if (bad[r] || !(e2u[r] > 0.0)) continue;
      const double sc = score(e2u[r], logu[r]);
      if (sc > fine_best + (std::isfinite(fine_best) ? kTieMargin : 0.0)) {
        fine_best = sc;
        hyper_.signal_var = e2u[r] / sn;
        hyper_.noise_var = hyper_.signal_var * ratios[r];
      }
    }
    if (std::isfinite(fine_best)) best = fine_best;
  }
  ready_ = std::isfinite(best);
  // What the leave-one-out calls noise is the reading noise plus every structure shorter than
  // the neighbours resolve (on sparse readings, most of the residual). Only the receiver's noise
  // is noise for a query: the rest is latent, unknown at the query as at the held-out reading.
  // The solve keeps the leave-one-out's total (the mean does not change).
  const double dup = duplicate_noise_var();
  hyper_.reading_noise_var = hyper_.duplicates >= kMinDuplicates ? dup : kReadingNoisePriorVar;
  hyper_.unresolved_var = std::max(hyper_.noise_var - hyper_.reading_noise_var, 0.0);
}

double LocalCorrection::duplicate_noise_var() {
  double sum = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    std::uint32_t idx[K];
    double d2[K];
    if (neighbours(pts_[i], kDuplicateRadius, i, idx, d2) == 0) continue;
    const double e = res_[i] - res_[idx[0]];
    sum += 0.5 * e * e;
    ++count;
  }
  hyper_.duplicates = count;
  return count > 0 ? sum / count : 0.0;
}

void LocalCorrection::predict(const LocationPair& qp, double& mean, double& var) const {
  mean = 0.0;
  var = 0.0;
  if (!ready_) return;
  double q[4];
  to_mh(qp, q);
  std::uint32_t idx[K];
  double d2[K];
  const double l = hyper_.lengthscale;
  const int k = neighbours(q, kSearchLengthscales * l, ReadingStore::kCapacity, idx, d2);
  double a[K * K] = {}, ks[K] = {};
  fill(q, idx, k, 0.5 / (l * l), a, ks);
  double r[K];
  for (int j = 0; j < k; ++j) r[j] = res_[idx[j]];
  const double rho = hyper_.noise_var / hyper_.signal_var;
  double mu, v;
  bool ok;
  solve_ratios<1>(a, ks, r, k, &rho, &mu, &v, &ok);
  mean = mu;
  var = hyper_.signal_var * v + hyper_.unresolved_var;
}

}  // namespace commap::estimation
