// The planning jobs the worker runs (a robot's worker thread, or the simulator inline): a path
// to a destination, and a leader's Algorithm 1 or 2 (refit the GP on every reading held, then the
// PM or RM planner with the GP's variance as utility, then the leader's path). Everything they
// touch was sized at creation; they never allocate.
#include <algorithm>
#include <cmath>

#include "estimation/budget.hpp"
#include "firmware/node_impl.hpp"

namespace commap::firmware {

namespace {

struct Stopwatch {
  const hal::Clock* clock;
  hal::Nanos start;
  double elapsed_s() const { return static_cast<double>(clock->now() - start) / 1e9; }
};

double elapsed_of(const void* ctx) { return static_cast<const Stopwatch*>(ctx)->elapsed_s(); }

struct PlanContext {
  Node::Impl* node;
  Stopwatch watch;
  double limit_s;
};

void gp_utility(void* ctx, std::span<const planning::PairCandidate> candidates, std::span<double> utility) {
  Node::Impl& s = *static_cast<PlanContext*>(ctx)->node;
  const std::size_t n = std::min(candidates.size(), s.utility_pairs.size());
  for (std::size_t i = 0; i < n; ++i) s.utility_pairs[i] = {candidates[i].a, candidates[i].b, candidates[i].walls};
  s.map->pm_utility(std::span<const estimation::LocationPair>(s.utility_pairs.data(), n), utility.first(n));
  // Relative to the field's prior: under the reciprocal kernel a pair's prior variance is larger
  // the closer its ends are (f(a, a) is its own reverse), so raw variance would send the pair to
  // stand side by side, where a reading says least. Divided by it, every pair starts equal, as
  // under the seed's isotropic kernel, and the utility is the variance left in units of the
  // field's (which also survives a fit whose signal variance is tiny). Not by the whole prior:
  // beta's share grows with distance ((10 log10 d)^2 for the path loss), and dividing by it
  // sent the pairs to short links for their shortness; the posterior's beta share stays in the
  // numerator, so links longer than any read are worth driving to.
  for (std::size_t i = 0; i < n; ++i) {
    const double prior = s.map->prior_field_var(s.utility_pairs[i]);
    utility[i] = prior > 0.0 ? utility[i] / (2.0 * prior) : 0.0;
  }
}

bool plan_time_up(void* ctx) {
  const PlanContext& c = *static_cast<PlanContext*>(ctx);
  return c.watch.elapsed_s() > c.limit_s;
}

}  // namespace

bool Node::Impl::compute_path(Vec2 from, Vec2 to, planning::Path& out) {
  out.waypoints.clear();
  if (!field->start(to)) return false;  // settled as far as the paths below ask
  if (field->path_to_source(from, out) == planning::PathStatus::kOk) return true;
  // The robot may stand in the inflated margin of an obstacle (the estimate drifts, the
  // footprint grazes a wall): start from the nearest free place within a metre.
  const planning::FreeSpace& fs = *world.free_space;
  for (double r = fs.resolution(); r <= 1.0; r += fs.resolution()) {
    for (int k = 0; k < 16; ++k) {
      const double a = k * (2.0 * M_PI / 16.0);
      const Vec2 p{from.x + r * std::cos(a), from.y + r * std::sin(a)};
      if (!fs.is_free(p)) continue;
      if (field->path_to_source(p, out) == planning::PathStatus::kOk) return true;
    }
  }
  return false;
}

void Node::Impl::plan_region(planning::UtilityFn utility, void* utility_ctx, planning::StopFn stop, void* stop_ctx,
                             JobReport& r) {
  Job& job = jobs.job();
  planning::RmPlanInput in;
  in.leader = job.leader;
  in.followers = job.rm.followers.span();
  in.other_centres = job.rm.other_centres.span();
  in.range_m = config.limits.range_m;
  in.d_min_m = d_min_m;
  in.regions = config.limits.rm_regions;
  in.waypoints = job.rm.waypoints;
  job.rm.plan = rm_planner->plan(in, rng, utility, utility_ctx, stop, stop_ctx);
  const planning::RmPlan& p = job.rm.plan;
  // Pairs scored: kRegionPoints per scored region and the region's grid (the cost model's unit).
  r.candidates_scored = p.regions_scored * static_cast<int>(planning::RmPlanner::kRegionPoints) + p.grid_points;
  job.ok = p.found() && compute_path(job.leader, p.centre, job.path);
  r.paths = 1;
}

JobReport Node::Impl::run_job() {
  Job& job = jobs.job();
  JobReport r;
  const hal::Clock* timer = board.timer != nullptr ? board.timer : board.clock;
  const Stopwatch watch{timer, timer->now()};
  if (job.kind == JobKind::kPath) {
    job.ok = compute_path(job.from, job.to, job.path);
    r.paths = 1;
  } else if ((job.kind == JobKind::kPlanPair || job.kind == JobKind::kPlanRegion) && map != nullptr) {
    // Line 3: the GP on every reading this leader holds.
    const std::span<const estimation::Reading> all = log.readings().first(std::min(job.readings, log.size()));
    (void)map->merge(all);
    // And the polls no one answered (the map's store keeps them apart from the readings).
    (void)map->merge(log.censored().first(std::min(job.censored, log.censored_size())));
    const estimation::FitReport fit = [&] {
      if (config.wall_clock_budgets) {
        const estimation::DeadlineBudget budget(elapsed_of, &watch, config.limits.fit_budget_s);
        return map->fit(budget);
      }
      const estimation::EvaluationBudget budget(config.fit_evaluations);
      return map->fit(budget);
    }();
    r.fitted = fit.fitted;
    r.readings = fit.readings;
    r.inducing = fit.inducing;
    r.evaluations = fit.evaluations;
    if (job.kind == JobKind::kPlanRegion) {  // RM: Algorithm 2
      PlanContext ctx{this, {timer, timer->now()}, config.limits.plan_budget_s};
      plan_region(gp_utility, &ctx, config.wall_clock_budgets ? plan_time_up : nullptr, &ctx, r);
      r.wall_s = watch.elapsed_s();
      return r;
    }
    // Lines 1-2, 4-7.
    planning::PmPlanInput in;
    in.leader = job.leader;
    in.follower = job.follower;
    in.joint = job.joint.span();
    in.range_m = config.limits.range_m;
    in.d_min_m = d_min_m;
    in.candidates = config.limits.candidates;
    PlanContext ctx{this, {timer, timer->now()}, config.limits.plan_budget_s};
    job.plan = planner->plan(in, rng, gp_utility, &ctx, config.wall_clock_budgets ? plan_time_up : nullptr, &ctx);
    r.candidates_scored = job.plan.scored;
    job.ok = job.plan.found && compute_path(job.leader, job.plan.leader_target, job.path);
    r.paths = 1;
  }
  r.wall_s = watch.elapsed_s();
  return r;
}

}  // namespace commap::firmware
