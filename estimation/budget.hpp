// How a bounded, anytime fit knows when to stop. estimation/ never reads a clock: the caller
// passes a Budget, and the fit asks it before each unit of work (one hyperparameter
// evaluation, i.e. one O(n M^2) pass over the stored readings; after the fit, one EP sweep over
// the censored readings) whether it may start another.
#pragma once

#include <cstdint>

namespace commap::estimation {

class Budget {
 public:
  virtual ~Budget() = default;
  // Asked before each evaluation after the first (the fit always does one, at the warm start).
  virtual bool may_start(std::uint32_t evaluations_done) const = 0;
  // Asked after the fit, before each sweep of EP over the censored readings after the first
  // (CommMap::run_ep: one sweep always, so the silent polls enter the posterior; at most its
  // fixed schedule of 8 or 3). By default yes: a count of evaluations bounds the work, and EP's
  // schedule is bounded work too.
  virtual bool may_sweep(int sweeps_done) const {
    (void)sweeps_done;
    return true;
  }
};

// A fixed number of evaluations: deterministic, for tests and reproducible runs.
class EvaluationBudget final : public Budget {
 public:
  explicit EvaluationBudget(std::uint32_t max_evaluations) : max_(max_evaluations) {}
  bool may_start(std::uint32_t done) const override { return done < max_; }

 private:
  std::uint32_t max_;
};

// A time budget over a caller-supplied clock: elapsed(ctx) returns seconds since the fit began.
// Another evaluation starts only if, at the average cost so far, it would end within the limit,
// so a fit overruns its budget by at most the spread of one evaluation's cost.
class DeadlineBudget final : public Budget {
 public:
  using ElapsedFn = double (*)(const void* ctx);
  DeadlineBudget(ElapsedFn elapsed, const void* ctx, double limit_s, std::uint32_t max_evaluations = 1000)
      : elapsed_(elapsed), ctx_(ctx), limit_s_(limit_s), max_(max_evaluations) {}
  bool may_start(std::uint32_t done) const override {
    if (done >= max_) return false;
    const double t = elapsed_(ctx_);
    const double per_eval = done > 0 ? t / done : 0.0;
    return t + per_eval <= limit_s_;
  }
  // The same rule for EP's sweeps, at their own average cost (a sweep is a pass over the
  // censored readings, not over the readings).
  bool may_sweep(int sweeps_done) const override {
    const double t = elapsed_(ctx_);
    if (sweeps_done <= 0) {
      sweep_start_ = t;
      return true;
    }
    const double per_sweep = (t - sweep_start_) / sweeps_done;
    return t + per_sweep <= limit_s_;
  }

 private:
  ElapsedFn elapsed_;
  const void* ctx_;
  double limit_s_;
  std::uint32_t max_;
  mutable double sweep_start_ = 0.0;  // elapsed when EP's first sweep was allowed
};

}  // namespace commap::estimation
