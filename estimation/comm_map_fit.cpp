// CommMap's bounded, anytime fit. Full: inducing pairs by k-means, a line search on the
// log-lengthscale(s) with the variances and mean parameters in closed form at every step, then
// Adam steps on the pairs and lengthscales up the bound's gradient. Warm (a refit after a few
// new readings): the previous optimum on the sums add() kept current, then a few Adam steps
// that continue the previous fit's. Asks the Budget before each data pass and keeps the best
// state seen.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "estimation/comm_map.hpp"
#include "estimation/line_search.hpp"

namespace commap::estimation {
namespace {

// The outer search's first step: a factor of 2 in the lengthscale (then doubling, see
// bracket_max), so a start 100 times off is bracketed in about 6 passes.
const double kLengthscaleStep = std::log(2.0);
// It stops at a bracket of 10 % in the lengthscale: the bound is flat there compared with what
// a pass costs, and the inducing-pair steps move the lengthscale afterwards anyway.
const double kLengthscaleTolerance = std::log(1.10);
// ARD searches its two axes in turn, twice (the optimum of one moves with the other).
constexpr int kArdRounds = 2;
// Adam rates per step: 0.05 lengthscales for the pairs, 0.15 in log-lengthscale (measured on
// the office comparison data: the lengthscale otherwise lags the pairs).
constexpr double kPairRate = 0.05, kLogLengthscaleRate = 0.15;
// A warm refit re-places the inducing pairs (warm-started k-means, one pass) when the readings
// added since the last fit are covered by them less than this fraction as well as the readings
// then were (their Nystrom share of k0_ii). Kept pairs out of reach of new readings leave those
// to the noise and the trace term, which pulls s2 down: in the office missions warm refits
// halved the signal variance and the map claimed 3 dB where it was 6 dB off. Measured on 20
// realistic missions (README.md, "Warm refits").
constexpr double kWarmReach = 0.75;

}  // namespace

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
  return vfe_.optimum(ts_, ks_.kdiag, config_.noise_var_min, out);
}

// Each axis: bracket the maximum from the best point so far, then golden-section refinement;
// every probe is one evaluate(), i.e. one data pass, charged to the budget.
void CommMap::search_lengthscales(const Budget& budget, std::uint32_t& evals, Hyperparameters& best_h,
                                  double& best_f, bool& stopped) {
  const double lmin = std::log(config_.lengthscale_min), lmax = std::log(config_.lengthscale_max);
  double best_x[2] = {std::clamp(std::log(hyper_.lengthscale[0]), lmin, lmax),
                      std::clamp(std::log(hyper_.lengthscale[1]), lmin, lmax)};
  Hyperparameters h;
  best_f = evaluate(best_x, h);  // the warm start always runs
  ++evals;
  best_h = h;
  best_ks_ = ks_;
  const bool ard = config_.kernel == KernelKind::kArd;
  const int axes = ard ? 2 : 1, rounds = ard ? kArdRounds : 1;
  for (int round = 0; round < rounds && !stopped; ++round) {
    for (int axis = 0; axis < axes && !stopped; ++axis) {
      // f at coordinate `axis` = t (the other at its best).
      auto probe = [&](double t, double& f) {
        if (!budget.may_start(evals)) { stopped = true; return false; }
        double y[2] = {best_x[0], best_x[1]};
        y[axis] = std::clamp(t, lmin, lmax);
        f = evaluate(y, h);
        ++evals;
        if (f > best_f) { best_f = f; best_h = h; best_x[0] = y[0]; best_x[1] = y[1]; best_ks_ = ks_; }
        return true;
      };
      Bracket br;
      if (!bracket_max(probe, best_x[axis], best_f, kLengthscaleStep, lmin, lmax, br)) break;
      (void)golden_section_max(probe, br, kLengthscaleTolerance);
    }
  }
}

FitReport CommMap::fit(const Budget& budget) { return fit(budget, FitOptions{}); }

// The previous fit's state can be continued: it exists, it has the M a fit would choose now,
// and nothing but add() has changed it since (so its sums are those of every stored reading at
// its pairs and lengthscales).
bool CommMap::warm_possible() const {
  if (!warm_state_ || m_ == 0) return false;
  // k-means places min(M, n) pairs: a map that had fewer readings than M gets its M now.
  return static_cast<std::size_t>(m_) == std::min(static_cast<std::size_t>(config_.inducing), store_.size());
}

bool CommMap::fits_warm(const FitOptions& options) const {
  if (store_.empty() || !warm_possible()) return false;
  if (options.mode == FitMode::kWarm) return true;
  if (options.mode == FitMode::kFull) return false;
  const std::size_t n = store_.size();
  if (n <= readings_at_fit_) return false;  // nothing new since the last fit
  const double grown = static_cast<double>(n - readings_at_full_fit_);
  return grown <= options.warm_growth * static_cast<double>(readings_at_full_fit_);
}

FitReport CommMap::fit(const Budget& budget, const FitOptions& options) {
  FitReport rep;
  if (store_.empty()) return rep;
  ++fits_;
  share_lengthscale(hyper_);
  if (fits_warm(options)) return warm_fit(budget, options, rep);
  // kAuto's full fit keeps the previous state as a candidate: its optimum on the current sums
  // costs no data pass, and a full fit cut short by its budget (0.25 s at replanning) may end
  // below it.
  keep_previous_ = false;
  if (options.mode == FitMode::kAuto && warm_possible() && factorize()) {
    prev_h_ = hyper_;
    prev_f_ = vfe_.optimum(ts_, ks_.kdiag, config_.noise_var_min, prev_h_);
    if (std::isfinite(prev_f_)) {
      keep_previous_ = true;
      prev_z_ = z_;
      prev_ks_ = ks_;
      prev_adam_pairs_ = adam_pairs_;
      prev_adam_log_len_ = adam_log_len_;
    }
  }
  return full_fit(budget, rep);
}

FitReport CommMap::full_fit(const Budget& budget, FitReport rep) {
  kmeans_.run(store_.readings(), kernel(), config_.inducing, m_, z_);
  m_ = static_cast<int>(z_.cols());
  std::uint32_t evals = 0;
  Hyperparameters best_h;
  double best_f = -INFINITY;
  bool stopped = false;
  search_lengthscales(budget, evals, best_h, best_f, stopped);
  // Then move the inducing pairs themselves up the bound, from the best lengthscales.
  if (config_.inducing_steps > 0 && !stopped) {
    hyper_ = best_h;
    scale_inducing();
    ks_ = best_ks_;
    if (factorize()) optimise_inducing(budget, evals, best_h, best_f, config_.inducing_steps, false);
  }
  if (keep_previous_ && static_cast<int>(prev_z_.cols()) == m_ && prev_f_ > best_f) {
    z_ = prev_z_;
    best_h = prev_h_;
    best_ks_ = prev_ks_;
    adam_pairs_ = prev_adam_pairs_;
    adam_log_len_ = prev_adam_log_len_;
    rep.kept_previous = true;
  }
  keep_previous_ = false;
  // Counted from here even when the previous state won: the next full fit comes after as much
  // growth again, not at every refit.
  readings_at_full_fit_ = store_.size();
  return finish_fit(budget, best_h, evals, rep);
}

// The previous optimum on its current sums (add() put the new readings in), then a few Adam
// steps that continue the previous fit's.
FitReport CommMap::warm_fit(const Budget& budget, const FitOptions& options, FitReport rep) {
  Hyperparameters best_h = hyper_;
  double best_f = factorize() ? vfe_.optimum(ts_, ks_.kdiag, config_.noise_var_min, best_h) : -INFINITY;
  ++total_evaluations_;
  if (!std::isfinite(best_f)) {  // the kept state no longer factors: start over
    warm_state_ = false;
    return full_fit(budget, rep);
  }
  std::uint32_t evals = 1;
  // The new readings' share of k0_ii that the kept pairs reach, against the readings' at the
  // last fit: far below, the pairs are moved to the data (k-means from the current pairs, then
  // the sums rebuilt at them: one data pass) before the closed-form optimum.
  const double new_kdiag = ks_.kdiag - kdiag_at_fit_, new_trace = vfe_.trace_phi() - trace_at_fit_;
  if (kdiag_at_fit_ > 0.0 && new_kdiag > 0.0 &&
      new_trace < kWarmReach * (trace_at_fit_ / kdiag_at_fit_) * new_kdiag && budget.may_start(evals)) {
    kmeans_.run(store_.readings(), kernel(), config_.inducing, m_, z_);
    scale_inducing();
    rebuild_sums();
    ++evals;
    ++total_evaluations_;
    best_h = hyper_;
    best_f = factorize() ? vfe_.optimum(ts_, ks_.kdiag, config_.noise_var_min, best_h) : -INFINITY;
    if (!std::isfinite(best_f)) {
      warm_state_ = false;
      return full_fit(budget, rep);
    }
    rep.moved_pairs = true;
  }
  best_ks_ = ks_;
  const int steps = std::min(std::max(options.warm_steps, 0), config_.inducing_steps);
  if (steps > 0) optimise_inducing(budget, evals, best_h, best_f, steps, true);
  rep.warm = true;
  return finish_fit(budget, best_h, evals, rep, WallOffsets::Tau2::kKeep);
}

// Restores the best state seen (its hyperparameters, scaled pairs and sums) and builds its
// factorisation and the posterior.
FitReport CommMap::finish_fit(const Budget& budget, const Hyperparameters& best_h, std::uint32_t evals, FitReport rep,
                              WallOffsets::Tau2 offsets) {
  hyper_ = best_h;
  scale_inducing();
  ks_ = best_ks_;
  const bool factored = factorize();
  if (factored) {  // the reach of the pairs over these readings, for the next warm fit
    trace_at_fit_ = vfe_.trace_phi();
    kdiag_at_fit_ = ks_.kdiag;
  }
  const bool ok = factored && build_posterior(offsets, &budget);
  warm_state_ = ok;
  readings_at_fit_ = store_.size();
  rep.fitted = ok;
  rep.evaluations = evals;
  rep.bound = bound_;
  rep.inducing = m_;
  rep.readings = ts_.n;
  return rep;
}

// Adam ascent on the scaled inducing pairs and the log-lengthscale(s), from the fit's best state
// (factorisation current, `best_h` its inner optimum, `best_f` its bound). Each step is a
// gradient pass and a bound evaluation (two data passes, both charged to the budget); the best
// state seen is kept, its sums left in best_ks_ and its pairs in z_. `resume` continues the
// moments of the previous fit's steps (a warm fit continues one ascent on a slowly growing
// data set) instead of starting afresh, whose first step moves every coordinate by the full rate.
void CommMap::optimise_inducing(const Budget& budget, std::uint32_t& evals, Hyperparameters& best_h,
                                double& best_f, int steps, bool resume) {
  if (steps <= 0 || m_ < 2) return;
  const bool ard = config_.kernel == KernelKind::kArd;
  const double lmin = std::log(config_.lengthscale_min), lmax = std::log(config_.lengthscale_max);
  if (!resume || !adam_pairs_.started(m_, kInputDim)) {
    adam_pairs_.reset(m_, kInputDim);
    adam_log_len_.reset(2, 1);
  }
  best_zs_ = zs_;
  Hyperparameters h = best_h;
  for (int step = 0; step < steps; ++step) {
    if (!budget.may_start(evals)) break;
    double gl[2];
    inducing_gradient(h, grad_, gl);
    ++evals;
    ++total_evaluations_;
    if (!grad_.allFinite() || !std::isfinite(gl[0]) || !std::isfinite(gl[1])) break;
    if (!ard) gl[0] = gl[1] = gl[0] + gl[1];
    zs_ += adam_pairs_.step(grad_, kPairRate);
    const Eigen::Vector2d& dl = adam_log_len_.step(Eigen::Vector2d(gl[0], gl[1]), kLogLengthscaleRate);
    // The lengthscale step keeps the pairs where they are in metres: rescale their coordinates.
    for (int g = 0; g < 2; ++g) {
      const double old_len = hyper_.lengthscale[g];
      hyper_.lengthscale[g] = std::exp(std::clamp(std::log(old_len) + dl(g), lmin, lmax));
      zs_.col(2 * g) *= old_len / hyper_.lengthscale[g];
      zs_.col(2 * g + 1) *= old_len / hyper_.lengthscale[g];
    }
    if (!budget.may_start(evals)) break;  // the moved pairs are dropped: best_zs_ is restored
    rebuild_sums();
    ++evals;
    ++total_evaluations_;
    if (!factorize()) break;
    h = hyper_;
    const double f = vfe_.optimum(ts_, ks_.kdiag, config_.noise_var_min, h);
    if (f > best_f) {
      best_f = f;
      best_h = h;
      best_zs_ = zs_;
      best_ks_ = ks_;
    }
  }
  // Back to the best pairs, in metres.
  zs_ = best_zs_;
  PairKernel(config_.kernel, best_h.lengthscale).unscale(zs_, z_);
}

}  // namespace commap::estimation
