// commap-sim's world: loading, start poses and test pairs.
#include "tools/commap-sim/sim_world.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/rng.hpp"
#include "hal/fake/signal_params.hpp"
#include "planning/distance_field.hpp"
#include "planning/environments.hpp"
#include "planning/wall_count.hpp"

namespace commap::sim {

std::uint64_t stream_seed(std::uint64_t seed, Stream s, int robot) {
  // Each stream mixes the seed with its tag and robot, so streams never share a sequence.
  return splitmix64_mix(seed ^ splitmix64_mix(static_cast<std::uint64_t>(s) * 0x100 + static_cast<std::uint64_t>(robot)));
}

std::uint16_t SimWorld::walls(Vec2 a, Vec2 b) const {
  return static_cast<std::uint16_t>(std::clamp(planning::grid_wall_count(map_.grid, a, b), 0, 65535));
}

std::array<double, 4> SimWorld::bounds() const {
  const auto& g = map_.grid;
  return {g.origin().x, g.origin().y, g.origin().x + g.width_m(), g.origin().y + g.height_m()};
}

namespace {
// Room to turn on the spot at the start: the footprint's radius and 0.3 m more to any obstacle.
constexpr double kStartClearance = planning::FreeSpace::kTurtlebot2Radius + 0.3;

// Whether the --signal settings left what the can-any-robot-hear check compares as the signal
// file set it: then a signal no robot can hear under is the file's mistake.
bool same_audibility(const hal::fake::SignalParams& a, const hal::fake::SignalParams& b) {
  return a.p_d0_dbm == b.p_d0_dbm && a.cutoff_dbm == b.cutoff_dbm && a.tx_offset_db == b.tx_offset_db;
}
}  // namespace

std::vector<Pose2> start_poses(const planning::FreeSpace& fs, int robots, double spacing_m, int* component) {
  std::vector<Pose2> out;
  *component = -1;
  if (fs.component_count() == 0 || robots <= 0) return out;
  // The anchor: the largest component's cell nearest the lower-left corner (smallest x + y).
  const int comp = 0;
  planning::CellIndex anchor{-1, -1};
  int best = -1;
  for (int row = 0; row < fs.height(); ++row)
    for (int col = 0; col < fs.width(); ++col)
      if (fs.component(planning::CellIndex{col, row}) == comp && fs.clearance({col, row}) >= kStartClearance &&
          (best < 0 || col + row < best)) {
        best = col + row;
        anchor = {col, row};
      }
  *component = comp;
  const Vec2 a = fs.centre_of(anchor);
  struct Candidate {
    double d;
    int i, j;
  };
  std::vector<Candidate> lattice;
  const int span = 4 * robots + 8;
  for (int j = 0; j < span; ++j)
    for (int i = 0; i < span; ++i) lattice.push_back({std::hypot(i, j), i, j});
  std::sort(lattice.begin(), lattice.end(), [](const Candidate& x, const Candidate& y) {
    if (x.d != y.d) return x.d < y.d;
    if (x.j != y.j) return x.j < y.j;
    return x.i < y.i;
  });
  for (const Candidate& c : lattice) {
    const Vec2 p{a.x + c.i * spacing_m, a.y + c.j * spacing_m};
    if (fs.component(p) != comp || fs.clearance(fs.cell_of(p)) < kStartClearance) continue;
    out.push_back(Pose2{p.x, p.y, 0.0});
    if (static_cast<int>(out.size()) == robots) break;
  }
  return out;
}

std::vector<TestPair> draw_test_pairs(const hal::fake::TrueSignal& sw, const planning::OccupancyGrid& grid,
                                      const planning::FreeSpace& fs, int component, int count, std::uint64_t seed) {
  std::vector<TestPair> out;
  out.reserve(static_cast<std::size_t>(std::max(count, 0)));
  SplitMix64 rng(seed);  // specified bit for bit: the same test pairs with every standard library
  const double range = sw.params().range_m;
  const long max_draws = 1000L * count + 1000;
  for (long draws = 0; static_cast<int>(out.size()) < count && draws < max_draws; ++draws) {
    const auto a = fs.sample(rng, component), b = fs.sample(rng, component);
    if (!a || !b) break;
    if (distance(*a, *b) > range) continue;
    TestPair t;
    t.pair = {*a, *b, static_cast<std::uint16_t>(std::clamp(planning::grid_wall_count(grid, *a, *b), 0, 65535))};
    t.truth_dbm = sw.mean_dbm(*a, *b, -1);
    out.push_back(t);
  }
  return out;
}

Status SimWorld::build(const WorldSettings& s) {
  free_space_ = std::make_unique<planning::FreeSpace>(map_.grid);
  // Every robot's node builds a distance field over it (Node::create): checked here, named.
  if (Status st = planning::DistanceField::check(*free_space_); !st) return st;
  starts_ = start_poses(*free_space_, s.robots, s.start_spacing_m, &component_);
  if (static_cast<int>(starts_.size()) < s.robots) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "the largest free component has room for only %zu of the %d robots %g m apart",
                  starts_.size(), s.robots, s.start_spacing_m);
    return Error{buf};
  }
  test_pairs_ = draw_test_pairs(*signal_, map_.grid, *free_space_, component_, s.test_pairs, stream_seed(s.seed, Stream::kTestPairs));
  if (static_cast<int>(test_pairs_.size()) < s.test_pairs) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "only %zu of %d test pairs within R_c = %g m found in the free space",
                  test_pairs_.size(), s.test_pairs, range_m());
    return Error{buf};
  }
  return Done{};
}

Result<std::unique_ptr<SimWorld>> SimWorld::create(planning::LoadedMap map, const hal::fake::TrueSignalSettings& signal,
                                                   const WorldSettings& s) {
  std::unique_ptr<SimWorld> w(new SimWorld());
  w->name_ = s.env;
  w->map_ = std::move(map);
  w->signal_ = hal::fake::make_true_signal(w->map_.grid, signal);
  w->realistic_ = signal.realistic.has_value();
  if (Status st = w->build(s); !st) return st.error();
  return w;
}

Result<std::unique_ptr<SimWorld>> SimWorld::load(const WorldSettings& s) {
  auto yaml = planning::resolve_environment(s.env);
  if (!yaml.ok()) {
    // As commap-world: an unknown name is bad usage; a known one whose file is missing is a
    // missing input.
    const bool known = s.env == "willow" || s.env == "grass" || s.env == "office" || s.env == "cluttered";
    return Error{"--env: " + yaml.error().message, known ? Error::Kind::kBadInput : Error::Kind::kUsage};
  }
  auto map = planning::load_map(yaml.value());
  if (!map.ok()) return Error{"--env: " + map.error().message};
  hal::fake::SignalParams p = hal::fake::paper_signal_params();
  if (!s.signal_file.empty()) {
    auto r = hal::fake::load_signal_params(s.signal_file, p);
    if (!r.ok()) return Error{"--signal-file: " + r.error().message};
    p = r.value();
  }
  hal::fake::TrueSignalSettings signal{p, std::nullopt};
  const Status st = hal::fake::apply_signal_settings(s.signal_settings, signal);
  // The message names the setting already ("--signal key=value: ..."); a bad value is a bad argument.
  if (!st.ok()) return Error{st.error().message, Error::Kind::kUsage};
  // The strongest mean signal is at d0 from the loudest transmitter: at or below the cutoff no
  // robot ever hears another, and the mission ran to its end only to report no readings.
  if (const std::string why = hal::fake::inaudible(signal.params); !why.empty()) {
    // The file's, unless a --signal setting changed what is compared: named at its line, bad input.
    if (!s.signal_file.empty() && same_audibility(p, signal.params)) {
      auto named = hal::fake::load_signal_params(s.signal_file, hal::fake::paper_signal_params(), true);
      if (!named.ok()) return Error{"--signal-file: " + named.error().message};
    }
    return Error{"--signal: " + why, Error::Kind::kUsage};
  }
  auto w = create(std::move(map.value()), signal, s);
  if (!w) return Error{"--env " + s.env + ": " + w.error().message};
  w.value()->yaml_ = yaml.value();
  return w;
}

}  // namespace commap::sim
