// The realistic test signal: per-piece wall losses, symmetric correlated shadowing over the pair,
// obstacles missing from the map (see realistic_signal.hpp).
#include "hal/fake/realistic_signal.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <string>

#include "planning/free_space.hpp"
#include "planning/grid_ray.hpp"

namespace commap::hal::fake {

using planning::Cell;
using planning::CellIndex;

namespace {

// Stream tags, so that the walls, the features and the obstacles draw from unrelated sequences
// of one seed (changing the number of features does not move the obstacles).
constexpr std::uint64_t kWallStream = 0x77a11ULL;
constexpr std::uint64_t kFeatureStream = 0xfea7ULL;
constexpr std::uint64_t kObstacleStream = 0x0b57ULL;

std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream) { return splitmix64_mix(seed ^ splitmix64_mix(stream)); }

std::string shown(std::string_view s) { return "'" + std::string(s.substr(0, 40)) + "'"; }

}  // namespace

Status apply_realistic_setting(std::string_view key, std::string_view value, std::string_view source,
                               RealisticParams& p, bool* known) {
  *known = true;
  auto fail = [&](const char* need) {
    return Error{std::string(source) + ": signal." + std::string(key) + ": " + need + ", got " + shown(value)};
  };
  double v = 0.0;
  {
    std::string_view s = value;
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) v = NAN;
  }
  auto in = [&](double lo, double hi, bool lo_open) { return v <= hi && (lo_open ? v > lo : v >= lo); };
  auto integer = [&](double lo, double hi) { return in(lo, hi, false) && v == std::floor(v); };
  if (key == "wall_loss_median_db") {
    if (!in(0, 100, true)) return fail("must be a number > 0 and <= 100 (dB)");
    p.wall_loss_median_db = v;
  } else if (key == "wall_loss_log_sd") {
    if (!in(0, 3, false)) return fail("must be a number >= 0 and <= 3");
    p.wall_loss_log_sd = v;
  } else if (key == "shadow_sd_db") {
    if (!in(0, 30, false)) return fail("must be a number >= 0 and <= 30 (dB)");
    p.shadow_sd_db = v;
  } else if (key == "shadow_length_m") {
    if (!in(0, 1000, true)) return fail("must be a number > 0 and <= 1000 (metres)");
    p.shadow_length_m = v;
  } else if (key == "shadow_features") {
    if (!integer(1, 4096)) return fail("must be an integer from 1 to 4096");
    p.shadow_features = static_cast<int>(v);
  } else if (key == "missing_obstacles") {
    if (!integer(0, 1000)) return fail("must be an integer from 0 to 1000");
    p.missing_obstacles = static_cast<int>(v);
  } else if (key == "missing_radius_m") {
    if (!in(0, 10, true)) return fail("must be a number > 0 and <= 10 (metres)");
    p.missing_radius_m = v;
  } else if (key == "realistic_seed") {
    // Below 2^53, so that the decimal value is exact.
    if (!integer(0, 9007199254740992.0)) return fail("must be an integer from 0 to 2^53");
    p.seed = static_cast<std::uint64_t>(v);
  } else {
    *known = false;
  }
  return Done{};
}

RealisticSignal::RealisticSignal(const planning::OccupancyGrid& map, const RealisticParams& params)
    : params_(params), truth_(map) {
  const int w = truth_.width(), h = truth_.height();
  const double res = truth_.resolution();

  // (c) Missing obstacles: discs in free space well clear of everything, so each one is a wall
  // piece of its own and no map wall changes. Bounded draws: a crowded map gets fewer.
  if (params_.missing_obstacles > 0 && w > 0 && h > 0) {
    const planning::FreeSpace fs(map, 0.0);
    SplitMix64 rng(stream_seed(params_.seed, kObstacleStream));
    const double r = params_.missing_radius_m;
    const long max_draws = 200L * params_.missing_obstacles;
    for (long k = 0; k < max_draws && static_cast<int>(missing_.size()) < params_.missing_obstacles; ++k) {
      const Vec2 c{truth_.origin().x + rng.uniform() * truth_.width_m(), truth_.origin().y + rng.uniform() * truth_.height_m()};
      const CellIndex cell = truth_.cell_of(c);
      if (!truth_.in_bounds(cell) || fs.clearance(cell) < r + 1.5 * res) continue;
      bool apart = true;
      for (const Vec2& o : missing_) apart = apart && distance(o, c) >= 2.0 * r + 2.0 * res;
      if (!apart) continue;
      missing_.push_back(c);
      const int span = static_cast<int>(std::ceil(r / res)) + 1;
      for (int dr = -span; dr <= span; ++dr)
        for (int dc = -span; dc <= span; ++dc) {
          const CellIndex q{cell.col + dc, cell.row + dr};
          if (truth_.in_bounds(q) && distance(truth_.centre_of(q), c) <= r) truth_.set(q, Cell::kOccupied);
        }
    }
  }

  // (a) Wall pieces: 8-connected components of the occupied cells, labelled in scan order (so
  // the labels, and the losses drawn in that order, depend only on the grid and the seed).
  pieces_ = planning::WallPieces(truth_);
  SplitMix64 wall_rng(stream_seed(params_.seed, kWallStream));
  NormalSource wall_normal(wall_rng.next());
  for (int id = 0; id < pieces_.piece_count(); ++id)
    losses_.push_back(params_.wall_loss_median_db * std::exp(params_.wall_loss_log_sd * wall_normal.next()));

  // (b) Shadowing features: for k(x, x') = exp(-|x - x'|^2 / (2 l^2)) on x = (a, b) in R^4,
  // frequencies ~ N(0, I / l^2) and phases ~ U(0, 2 pi) give sqrt(2 / F) sum cos(w.x + phase)
  // with covariance k (Rahimi and Recht 2007).
  const int nf = std::max(1, params_.shadow_features);
  features_.resize(static_cast<std::size_t>(nf));
  NormalSource fn(stream_seed(params_.seed, kFeatureStream));
  SplitMix64 phase_rng(stream_seed(params_.seed, kFeatureStream + 1));
  const double inv_l = 1.0 / params_.shadow_length_m;
  for (Feature& f : features_) {
    f.wa_x = fn.next() * inv_l;
    f.wa_y = fn.next() * inv_l;
    f.wb_x = fn.next() * inv_l;
    f.wb_y = fn.next() * inv_l;
    f.phase = 2.0 * std::numbers::pi * phase_rng.uniform();
  }
  feature_scale_ = std::sqrt(2.0 / nf);
}

int RealisticSignal::component_of(CellIndex c) const {
  return pieces_.piece_of(c);
}

double RealisticSignal::path_loss_dbm(Vec2 a, Vec2 b) const {
  return mean_signal_dbm(params_.base, distance(a, b), 0);
}

double RealisticSignal::wall_loss_db(Vec2 a, Vec2 b) const {
  // The walk of planning::grid_segment_crossing (planning::walk_wall_runs), but each run adds the
  // loss of its wall piece. A run is one piece: the cells of a run are 4- or 8-neighbours.
  double loss = 0.0;
  int runs = 0;
  const int max_runs = std::max(0, params_.base.max_walls);
  const planning::WallWalk w = planning::walk_wall_runs(
      truth_.origin(), truth_.resolution(), a, b, [&](CellIndex c) { return truth_.at(c) == Cell::kOccupied; },
      [&](CellIndex c) {
        if (runs < max_runs) {
          ++runs;
          const int id = component_of(c);
          loss += id >= 0 ? losses_[static_cast<std::size_t>(id)] : params_.base.wall_factor_db;  // off the map
        }
        return true;
      });
  return w.complete ? loss : 0.0;
}

double RealisticSignal::field(Vec2 a, Vec2 b) const {
  double s = 0.0;
  for (const Feature& f : features_) s += std::cos(f.wa_x * a.x + f.wa_y * a.y + f.wb_x * b.x + f.wb_y * b.y + f.phase);
  return feature_scale_ * s;
}

double RealisticSignal::shadowing_db(Vec2 a, Vec2 b) const {
  if (params_.shadow_sd_db == 0.0) return 0.0;
  // g(a, b) + g(b, a) is symmetric; its variance is 2 + 2 k((a, b), (b, a)) = 2 + 2 e^{-|a-b|^2/l^2},
  // divided out so that every pair has the same marginal sd.
  const double d2 = (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y);
  const double l2 = params_.shadow_length_m * params_.shadow_length_m;
  const double var = 2.0 + 2.0 * std::exp(-d2 / l2);
  return params_.shadow_sd_db * (field(a, b) + field(b, a)) / std::sqrt(var);
}

double RealisticSignal::shadowing_correlation(Vec2 a, Vec2 b, Vec2 a2, Vec2 b2) const {
  const double l2 = params_.shadow_length_m * params_.shadow_length_m;
  auto k = [&](Vec2 p, Vec2 q, Vec2 p2, Vec2 q2) {
    const Vec2 dp = p - p2, dq = q - q2;
    return std::exp(-(dot(dp, dp) + dot(dq, dq)) / (2.0 * l2));
  };
  // Cov(g(x) + g(x~), g(y) + g(y~)) = 2 k(x, y) + 2 k(x, y~), with x~ the swapped pair.
  const double cov = 2.0 * k(a, b, a2, b2) + 2.0 * k(a, b, b2, a2);
  const double v1 = 2.0 + 2.0 * k(a, b, b, a), v2 = 2.0 + 2.0 * k(a2, b2, b2, a2);
  return cov / std::sqrt(v1 * v2);
}

double RealisticSignal::mean_dbm(Vec2 tx, Vec2 rx, int tx_robot) const {
  return path_loss_dbm(tx, rx) - wall_loss_db(tx, rx) + shadowing_db(tx, rx) + params_.base.tx_offset(tx_robot);
}

bool is_true_signal_preset(std::string_view name) { return name == "realistic" || signal_params_preset(name).has_value(); }

std::unique_ptr<TrueSignal> make_true_signal(std::string_view name, const planning::OccupancyGrid& grid, std::uint64_t seed) {
  if (name == "realistic") {
    RealisticParams p;
    p.seed = seed;
    return std::make_unique<RealisticSignal>(grid, p);
  }
  if (const auto p = signal_params_preset(name)) return std::make_unique<SeedSignal>(grid, *p);
  return nullptr;
}

}  // namespace commap::hal::fake
