// The firmware tests' team over the simulated board (see team_harness.hpp).
#include "tests/firmware/team_harness.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "planning/environments.hpp"
#include "tests/support/team_starts.hpp"

namespace commap::firmware::testing {

namespace {

Pose2 compose(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, wrap_angle(a.yaw + b.yaw)};
}

planning::LoadedMap load(const char* env) {
  auto m = planning::load_environment(env);
  if (!m.ok()) throw std::runtime_error(m.error().message);
  return std::move(m.value());
}

wire::TeamKey test_key() {
  return wire::TeamKey::from_hex("00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff").value();
}

}  // namespace

std::optional<double> Team::Links::signal_dbm(int from, int to) const {
  if (team->blackout_ || team->out_of_range_[static_cast<std::size_t>(from)] ||
      team->out_of_range_[static_cast<std::size_t>(to)])
    return std::nullopt;
  if (team->robots_[static_cast<std::size_t>(from)]->killed || team->robots_[static_cast<std::size_t>(to)]->killed)
    return std::nullopt;
  const Pose2 a = team->true_pose(from), b = team->true_pose(to);
  if (team->options_.range_m > 0.0 && std::hypot(a.x - b.x, a.y - b.y) > team->options_.range_m) return std::nullopt;
  const std::optional<double> s = team->signal_.reading({a.x, a.y}, {b.x, b.y}, from, team->noise_);
  if (!s && team->options_.ideal_links) return team->signal_.params().cutoff_dbm;
  return s;
}

Pose2 Team::true_pose(int i) const {
  const Robot& r = *robots_[static_cast<std::size_t>(i)];
  return compose(r.start, r.emu.true_pose());
}

Team::Team(const TeamOptions& o)
    : options_(o),
      map_(load(o.env)),
      signal_(map_.grid, hal::fake::paper_signal_params()),
      noise_(o.seed * 7919 + 13),
      out_of_range_(static_cast<std::size_t>(o.robots), false) {
  free_ = std::make_unique<planning::FreeSpace>(map_.grid);
  auto travel = planning::TravelTable::build(*free_);
  if (!travel.ok()) throw std::runtime_error(travel.error().message);
  travel_ = std::move(travel.value());
  hal::fake::MediumConfig mc;
  mc.loss = o.loss;
  mc.delay_min = static_cast<hal::Nanos>(o.delay_min_s * 1e9);
  mc.delay_max = static_cast<hal::Nanos>(o.delay_max_s * 1e9);
  mc.seed = o.seed;
  medium_ = std::make_unique<hal::fake::RadioMedium>(o.robots, links_, clock_, mc);
  const std::vector<Vec2> starts = test::corner_starts(*free_, o.robots);
  if (static_cast<int>(starts.size()) < o.robots) throw std::runtime_error("no room for the team in the corner");
  MissionConfig base;
  base.strategy = o.strategy;
  base.limits.minutes = o.minutes;
  base.limits.candidates = o.candidates;
  base.seed = o.seed;
  base.wall_clock_budgets = false;
  base.fit_evaluations = o.fit_evaluations;
  for (int i = 0; i < o.robots; ++i) {
    Member m;
    m.id = i;
    m.mac = hal::fake::sim_mac(i);
    if (o.strategy == Strategy::kPm) {
      m.role = i % 2 == 0 ? Role::kLeader : Role::kFollower;
      m.partner = i % 2 == 0 ? i + 1 : i - 1;
    } else if (o.strategy == Strategy::kRm) {
      const int g = o.group > 0 ? o.group : o.robots;
      const int leader = i / g * g;
      m.role = i == leader ? Role::kLeader : Role::kFollower;
      m.partner = i == leader ? -1 : leader;
    }
    (void)base.team.members.push_back(m);
  }
  const wire::TeamKey key = test_key();
  World world{&map_.grid, free_.get(), travel_.get()};
  for (int i = 0; i < o.robots; ++i) {
    hal::fake::KobukiEmulatorConfig ec;
    ec.seed = o.seed * 31 + static_cast<std::uint64_t>(i);
    ec.faults = o.faults;
    auto r = std::make_unique<Robot>(ec);
    r->start = {starts[static_cast<std::size_t>(i)].x, starts[static_cast<std::size_t>(i)].y, 0.0};
    r->rssi = std::make_unique<hal::fake::FakeRssiSource>(*medium_, i, clock_);
    MissionConfig c = base;
    c.self = i;
    c.start = r->start;
    Board b;
    b.clock = &clock_;
    b.base = &r->base;
    b.rssi = r->rssi.get();
    b.radio = &medium_->radio(i);
    b.timer = &timer_;
    auto node = Node::create(c, b, world, key);
    if (!node.ok()) throw std::runtime_error(node.error().message);
    r->node = std::move(node.value());
    robots_.push_back(std::move(r));
  }
}

Team::~Team() = default;

void Team::kill(int i) {
  Robot& r = *robots_[static_cast<std::size_t>(i)];
  r.node->halt();
  r.killed = true;
}

void Team::step() {
  constexpr hal::Nanos kPeriod = 20 * hal::kNanosPerMilli;
  (void)clock_.advance(kPeriod);
  for (auto& r : robots_) r->emu.step(kPeriod);
  for (int i = 0; i < size(); ++i) {
    Robot& r = *robots_[static_cast<std::size_t>(i)];
    if (r.killed || r.paused) continue;
    medium_->settle(i);
    r.node->run_due();
    if (r.node->job_waiting()) {
      const JobReport rep = r.node->run_job();
      const double cost = rep.fitted || rep.candidates_scored > 0 ? options_.job_cost_s : options_.path_cost_s;
      r.node->job_done(clock_.now() + static_cast<hal::Nanos>(cost * 1e9));
    }
  }
}

void Team::run_seconds(double s) {
  const int steps = static_cast<int>(std::lround(s * 50.0));
  for (int k = 0; k < steps; ++k) step();
}

}  // namespace commap::firmware::testing
