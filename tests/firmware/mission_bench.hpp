// A bench for one mission class (firmware/mission/) without a node: a fake team (what each
// teammate last said, who is in touch, every message sent), a job slot whose jobs the test
// finishes by hand, a path follower, a virtual clock. The unit tests of each state machine use it.
#pragma once

#include <array>
#include <variant>
#include <vector>

#include "firmware/mission/mission.hpp"
#include "hal/fake/virtual_clock.hpp"
#include "planning/free_space.hpp"
#include "planning/occupancy_grid.hpp"

namespace commap::firmware::testing {

// What a teammate's state says in a step of its mission: the facts its class's fill_state sets
// there (each class's tests check its side: the *SaysItsFacts* tests).
namespace heard {
using F = wire::StateFacts;
inline constexpr unsigned kNothing = 0;  // driving, waiting for a first directive, to its backup
inline constexpr unsigned kLeaderConnecting = F::kReplanning | F::kWaitsHere;
inline constexpr unsigned kLeaderPlanning = F::kReplanning | F::kPlanning;
inline constexpr unsigned kLeaderDirecting = F::kReplanning;
inline constexpr unsigned kArrived = F::kArrived | F::kWaitsHere;          // PM either role, RM follower done, RM leader at the centre, graph
inline constexpr unsigned kAtSafePlace = F::kAtSafePlace | F::kWaitsHere;  // RM follower
inline constexpr unsigned kLeaderSurveying = F::kSurveying;               // RM leader
}  // namespace heard

// The facts `m` says now, as its state message carries them.
inline unsigned says_now(const Mission& m) {
  wire::StateMsg s;
  m.fill_state(s);
  return s.facts;
}

class FakeTeam final : public TeamLink {
 public:
  bool send(const wire::Body& body) override {
    sent.push_back(body);
    return true;
  }
  bool connected(int peer, hal::Nanos) const override { return in_touch[static_cast<std::size_t>(peer)]; }
  bool two_way(int peer, hal::Nanos) const override { return in_touch[static_cast<std::size_t>(peer)] && hears_us; }
  const Peer& peer(int id) const override { return peers[static_cast<std::size_t>(id)]; }
  void poll_now(hal::Nanos) override { ++polls; }
  bool hears_us_now(int peer, hal::Nanos) const override {
    return in_touch[static_cast<std::size_t>(peer)] && hears_us && answered_now;
  }
  void probe(int, hal::Nanos) override { ++probes; }

  // Teammate `id` says `facts` (wire::StateFacts bits; `heard::` below) at `pos`, heard now.
  void state(int id, unsigned facts, hal::Nanos t, Vec2 pos = {}) {
    Peer& p = peers[static_cast<std::size_t>(id)];
    p.state.facts = static_cast<std::uint8_t>(facts);
    p.state.pose = {pos.x, pos.y, 0.0};
    p.last_state = p.last_heard = t;
  }
  template <typename T>
  int count() const {
    int n = 0;
    for (const wire::Body& b : sent) n += std::holds_alternative<T>(b) ? 1 : 0;
    return n;
  }
  template <typename T>
  const T& last() const {
    for (auto it = sent.rbegin(); it != sent.rend(); ++it)
      if (std::holds_alternative<T>(*it)) return std::get<T>(*it);
    static const T kNone{};
    return kNone;
  }

  std::array<Peer, ReadingLog::kMaxTakers> peers{};
  std::array<bool, ReadingLog::kMaxTakers> in_touch{};
  bool hears_us = true;
  bool answered_now = true;  // it answered within 2.5 s (else only at its last periodic poll)
  int polls = 0, probes = 0;
  std::vector<wire::Body> sent;
};

// Robots 0 (leader) and 1 (follower), or a solo team; the config is the test's to change before
// services() is taken.
struct MissionBench {
  explicit MissionBench(Strategy strategy = Strategy::kPm, int robots = 2) : grid(200, 200, 0.1, {0.0, 0.0}, planning::Cell::kFree),
                                                                            free_space(grid, 0.0), log(takers()) {
    config.strategy = strategy;
    for (int i = 0; i < robots; ++i) {
      Member m;
      m.id = i;
      m.mac = {0x02, 0, 0, 0, 0, static_cast<std::uint8_t>(i + 1)};
      if (strategy == Strategy::kPm) {
        m.role = i % 2 == 0 ? Role::kLeader : Role::kFollower;
        m.partner = i % 2 == 0 ? i + 1 : i - 1;
      } else if (strategy == Strategy::kRm) {
        m.role = i == 0 ? Role::kLeader : Role::kFollower;
        m.partner = i == 0 ? -1 : 0;
      }
      (void)config.team.members.push_back(m);
    }
  }
  static std::span<const int> takers() {
    static const int kIds[] = {0, 1, 2, 3};
    return kIds;
  }
  MissionServices services(int self) {
    config.self = self;
    const Member* m = config.team.find(self);
    return {&config, m, m->partner, &clock, &pose, &drive, &jobs, &team, &log, &counters, &rng, &free_space};
  }
  // The worker: runs the posted job by letting `fill` set its outputs; ready at once.
  template <typename Fill>
  bool finish_job(Fill fill) {
    if (!jobs.start()) return false;
    fill(jobs.job());
    jobs.finish({});
    jobs.deliver(clock.now());
    return true;
  }
  static planning::Path path(Vec2 from, Vec2 to) {
    planning::Path p;
    (void)p.waypoints.push_back(from);
    (void)p.waypoints.push_back(to);
    return p;
  }
  void advance_s(double s) { (void)clock.advance(seconds(s)); }
  // At the end of the path being driven (the follower keeps the path, no longer active).
  void arrive() {
    if (drive.path().waypoints.empty()) return;
    const Vec2 goal = drive.path().waypoints[drive.path().waypoints.size() - 1];
    pose = {goal.x, goal.y, 0.0};
    (void)drive.update(pose, 0.02);
  }

  MissionConfig config;
  planning::OccupancyGrid grid;
  planning::FreeSpace free_space;
  ReadingLog log;
  hal::VirtualClock clock{seconds(100.0)};
  Pose2 pose{1.0, 1.0, 0.0};
  PathFollower drive;
  NodeCounters counters;
  JobSlot jobs{counters.jobs};
  FakeTeam team;
  SplitMix64 rng{7};
};

}  // namespace commap::firmware::testing
