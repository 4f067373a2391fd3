// CommMap's bounded, anytime fit: inducing pairs by k-means over the readings, then a line
// search on the log-lengthscale(s) whose every step is one pass over the readings, with the
// variances and mean parameters solved in closed form on the sums at each step.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "estimation/comm_map.hpp"

namespace commap::estimation {
namespace {

// Deterministic generator for k-means++ seeding (the fit must be reproducible).
struct SplitMix {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
};

constexpr int kKMeansIterations = 8;

}  // namespace

// k-means in the kernel's scaled coordinates. Warm start: the previous inducing pairs when
// their number is unchanged, else k-means++ seeding. Empty clusters are re-seeded at the
// reading farthest from its centre. O(n M) per iteration, kKMeansIterations iterations. For the
// reciprocal kernel (a, b) and (b, a) are the same point: distances are the smaller of the two
// orientations', and a reading joins its centre in the orientation that is nearer, so no two
// centres end up as one pair and its reverse.
void CommMap::choose_inducing() {
  const auto data = store_.readings();
  const int n = static_cast<int>(data.size());
  const int target = std::min(config_.inducing, n);
  const double is = 1.0 / hyper_.lengthscale[0], id = 1.0 / hyper_.lengthscale[1];
  for (int i = 0; i < n; ++i) {
    const Reading& r = data[static_cast<std::size_t>(i)];
    kpts_[0][i] = r.pair.src.x * is; kpts_[1][i] = r.pair.src.y * is;
    kpts_[2][i] = r.pair.dst.x * id; kpts_[3][i] = r.pair.dst.y * id;
  }
  const bool rec = reciprocal();
  auto d2_plain = [&](int i, const double* c) {
    const double e0 = kpts_[0][i] - c[0], e1 = kpts_[1][i] - c[1], e2 = kpts_[2][i] - c[2], e3 = kpts_[3][i] - c[3];
    return e0 * e0 + e1 * e1 + e2 * e2 + e3 * e3;
  };
  auto d2_reversed = [&](int i, const double* c) {
    const double e0 = kpts_[2][i] - c[0], e1 = kpts_[3][i] - c[1], e2 = kpts_[0][i] - c[2], e3 = kpts_[1][i] - c[3];
    return e0 * e0 + e1 * e1 + e2 * e2 + e3 * e3;
  };
  auto d2 = [&](int i, const double* c) { return rec ? std::min(d2_plain(i, c), d2_reversed(i, c)) : d2_plain(i, c); };
  auto& centres = work_a_;  // 4 x M, column j = centre j
  centres.resize(4, target);
  auto set_centre = [&](int j, int i) { for (int c = 0; c < 4; ++c) centres(c, j) = kpts_[c][i]; };
  if (m_ == target) {
    for (int j = 0; j < target; ++j) {
      centres(0, j) = z_(0, j) * is; centres(1, j) = z_(1, j) * is;
      centres(2, j) = z_(2, j) * id; centres(3, j) = z_(3, j) * id;
    }
  } else {
    // k-means++: each next centre drawn with probability proportional to the squared distance
    // to the nearest centre so far (kdist_ keeps that distance per reading).
    SplitMix rng{0x5eedULL + static_cast<std::uint64_t>(n)};
    set_centre(0, static_cast<int>(rng.next() % static_cast<std::uint64_t>(n)));
    for (int i = 0; i < n; ++i) kdist_[i] = d2(i, centres.col(0).data());
    for (int j = 1; j < target; ++j) {
      double total = 0.0;
      for (int i = 0; i < n; ++i) total += kdist_[i];
      int pick = static_cast<int>(rng.next() % static_cast<std::uint64_t>(n));
      if (total > 0.0) {
        const double u = rng.uniform() * total;
        double acc = 0.0;
        for (int i = 0; i < n; ++i) {
          acc += kdist_[i];
          if (acc >= u && kdist_[i] > 0.0) { pick = i; break; }
        }
      }
      set_centre(j, pick);
      for (int i = 0; i < n; ++i) kdist_[i] = std::min(kdist_[i], d2(i, centres.col(j).data()));
    }
  }
  auto& sums = work_c_;
  for (int it = 0; it < kKMeansIterations; ++it) {
    sums.setZero(5, target);  // rows 0-3 coordinate sums, row 4 counts
    double far_d = -1.0;
    int far_i = 0;
    for (int i = 0; i < n; ++i) {
      double best = INFINITY;
      int arg = 0;
      bool flip = false;
      for (int q = 0; q < target; ++q) {
        const double d = d2_plain(i, centres.col(q).data());
        if (d < best) { best = d; arg = q; flip = false; }
        if (rec) {
          const double dr = d2_reversed(i, centres.col(q).data());
          if (dr < best) { best = dr; arg = q; flip = true; }
        }
      }
      for (int c = 0; c < 4; ++c) sums(c, arg) += kpts_[flip ? (c + 2) % 4 : c][i];
      sums(4, arg) += 1.0;
      if (best > far_d) { far_d = best; far_i = i; }
    }
    for (int q = 0; q < target; ++q) {
      if (sums(4, q) > 0.0) {
        for (int c = 0; c < 4; ++c) centres(c, q) = sums(c, q) / sums(4, q);
      } else {
        set_centre(q, far_i);
      }
    }
  }
  m_ = target;
  z_.resize(4, m_);
  for (int j = 0; j < m_; ++j) {
    z_(0, j) = centres(0, j) / is; z_(1, j) = centres(1, j) / is;
    z_(2, j) = centres(2, j) / id; z_(3, j) = centres(3, j) / id;
  }
}

// One step of the outer search: the sums at these lengthscales (one data pass), the
// factorisation, and the closed-form inner optimum. Returns the bound (-inf on failure).
double CommMap::evaluate(const double log_len[2], Hyperparameters& out) {
  out = hyper_;
  out.lengthscale[0] = std::exp(log_len[0]);
  out.lengthscale[1] = config_.kernel == KernelKind::kArd ? std::exp(log_len[1]) : out.lengthscale[0];
  hyper_.lengthscale[0] = out.lengthscale[0];
  hyper_.lengthscale[1] = out.lengthscale[1];
  scale_inducing();
  rebuild_sums();
  ++total_evaluations_;
  if (!factorize()) return -INFINITY;
  return inner_optimum(out);
}

FitReport CommMap::fit(const Budget& budget) {
  FitReport rep;
  if (store_.empty()) return rep;
  ++fits_;
  if (shared_lengthscale(config_.kernel)) hyper_.lengthscale[1] = hyper_.lengthscale[0];
  choose_inducing();
  const double lmin = std::log(config_.lengthscale_min), lmax = std::log(config_.lengthscale_max);
  double x[2] = {std::clamp(std::log(hyper_.lengthscale[0]), lmin, lmax),
                 std::clamp(std::log(hyper_.lengthscale[1]), lmin, lmax)};
  std::uint32_t evals = 0;
  Hyperparameters best_h = hyper_, h;
  double best_f = evaluate(x, h);
  ++evals;
  best_h = h;
  best_ks_ = ks_;
  double best_x[2] = {x[0], x[1]};
  bool stopped = false;
  // f at coordinate `axis` = t (other coordinate at its best); respects the budget.
  auto try_at = [&](int axis, double t, double& f) {
    if (stopped || !budget.may_start(evals)) { stopped = true; return false; }
    double y[2] = {best_x[0], best_x[1]};
    y[axis] = std::clamp(t, lmin, lmax);
    f = evaluate(y, h);
    ++evals;
    if (f > best_f) { best_f = f; best_h = h; best_x[0] = y[0]; best_x[1] = y[1]; best_ks_ = ks_; }
    return true;
  };
  const int axes = config_.kernel == KernelKind::kArd ? 2 : 1;
  const int rounds = axes == 2 ? 2 : 1;
  const double tol = std::log(1.10);
  for (int round = 0; round < rounds && !stopped; ++round) {
    for (int axis = 0; axis < axes && !stopped; ++axis) {
      // Bracket: step from the current best by a factor of 2 in the improving direction.
      const double x0 = best_x[axis];
      double f0 = best_f, fu = 0.0, fd = 0.0;
      double step = std::log(2.0);
      if (!try_at(axis, x0 + step, fu)) break;
      double a, b, c, fb;
      if (fu > f0) {
        a = x0; b = x0 + step; fb = fu;
        for (;;) {
          const double nx = std::min(b + 2.0 * step, lmax);
          if (nx <= b) { c = b; break; }
          double fn;
          if (!try_at(axis, nx, fn)) { c = nx; break; }
          if (fn <= fb) { c = nx; break; }
          a = b; b = nx; fb = fn; step *= 2.0;
        }
      } else {
        if (!try_at(axis, x0 - step, fd)) break;
        if (fd > f0) {
          c = x0; b = x0 - step; fb = fd;
          for (;;) {
            const double nx = std::max(b - 2.0 * step, lmin);
            if (nx >= b) { a = b; break; }
            double fn;
            if (!try_at(axis, nx, fn)) { a = nx; break; }
            if (fn <= fb) { a = nx; break; }
            c = b; b = nx; fb = fn; step *= 2.0;
          }
        } else {
          a = x0 - step; b = x0; c = x0 + step; fb = f0;
        }
      }
      // Golden-section refinement inside [a, c] around b.
      const double r = 0.5 * (3.0 - std::sqrt(5.0));
      while (!stopped && c - a > tol) {
        const bool left = (b - a) > (c - b);
        const double t = left ? b - r * (b - a) : b + r * (c - b);
        double ft;
        if (!try_at(axis, t, ft)) break;
        if (ft > fb) {
          if (left) { c = b; } else { a = b; }
          b = t; fb = ft;
        } else {
          if (left) { a = t; } else { c = t; }
        }
      }
      (void)fd;
    }
  }
  // The best state seen so far: its hyperparameters, scaled pairs and sums.
  auto restore_best = [&] {
    hyper_ = best_h;
    scale_inducing();
    ks_ = best_ks_;
  };
  // Then move the inducing pairs themselves up the bound, from the best lengthscales.
  if (config_.inducing_steps > 0 && !stopped) {
    restore_best();
    if (factorize()) optimise_inducing(budget, evals, best_h, best_f);
  }
  // Restore the best step's state and rebuild its factorisation and the posterior.
  restore_best();
  const bool ok = factorize() && build_posterior();
  rep.fitted = ok;
  rep.evaluations = evals;
  rep.bound = bound_;
  rep.inducing = m_;
  rep.readings = n_;
  return rep;
}

}  // namespace commap::estimation
