// One interface for the mission modes, in the manner of ArduPilot's flight modes: a class per
// strategy and role (PM leader and follower, RM leader and follower, RAND, graph), each with its
// own state, which the node enters at the mission's start, runs every mission period and exits
// at the end or a halt. What they share is passed in (MissionServices), not inherited.
#pragma once

#include <algorithm>
#include <cstdint>

#include "common/pose.hpp"
#include "common/rng.hpp"
#include "firmware/comms/team_link.hpp"
#include "firmware/drive/path_follower.hpp"
#include "firmware/mission/config.hpp"
#include "firmware/mission/job_slot.hpp"
#include "firmware/node_status.hpp"
#include "firmware/readings/reading_log.hpp"
#include "firmware/wire/messages.hpp"
#include "hal/clock.hpp"
#include "planning/free_space.hpp"

namespace commap::firmware {

inline constexpr hal::Nanos kSecond = hal::kNanosPerSecond;
inline hal::Nanos seconds(double s) { return static_cast<hal::Nanos>(s * 1e9); }

// The node's parts a mission uses; all outlive it.
struct MissionServices {
  const MissionConfig* config = nullptr;
  const Member* self = nullptr;
  int partner = -1;                      // PM: the pair's other robot; RM follower: its leader
  const hal::Clock* clock = nullptr;
  const Pose2* pose = nullptr;           // the estimate the mission drives on
  PathFollower* drive = nullptr;         // the path being followed
  JobSlot* jobs = nullptr;               // paths and plans, run by the worker
  TeamLink* team = nullptr;              // messages and what the teammates said
  const ReadingLog* log = nullptr;       // what a leader's plan fits on
  NodeCounters* counters = nullptr;
  SplitMix64* rng = nullptr;             // the node's one stream (RAND's destinations, the planners')
  const planning::FreeSpace* free_space = nullptr;
};

// Why a robot that is not following a path stands, for the time split (TimeSplit).
enum class Standing : std::uint8_t {
  kPlanning,     // its plan job runs
  kAtBackup,     // PM / RM step (6): at (or failing to reach) its backup; a path job: planning
  kOnTheWay,     // between the legs of a drive: a path job runs (planning) or it waits for its teammate
  kForTeammate,  // until its teammate is heard, acks, arrives or directs
};

// Step (3)'s deadline: the longer estimated arrival at cruise speed, plus the tolerance (4 % in
// the seed) and the turn and ramp at a path's start, which the travel estimate leaves out.
inline constexpr double kStartSlack_s = 5.0;
inline hal::Nanos arrival_deadline(const MissionLimits& limits, double travel_m, hal::Nanos t) {
  const double s = travel_m / limits.cruise_m_s * (1.0 + limits.deadline_tolerance) + kStartSlack_s;
  return t + seconds(std::min(s, 3600.0));
}

class Mission {
 public:
  virtual ~Mission() = default;
  Mission(const Mission&) = delete;
  Mission& operator=(const Mission&) = delete;

  // The mission's time zero (the node's first period).
  void enter(hal::Nanos start) {
    start_ = start;
    since_ = start;
  }
  // One mission period (10 Hz): the state machine's step.
  virtual void run(hal::Nanos t) = 0;
  // The mission time is over, or the robot was halted: nothing runs after this.
  void exit() { ended_ = true; }
  bool ended() const { return ended_; }

  // The state in the node's shared Mode, for telemetry only (reports, logs, metrics): teammates
  // hear the facts fill_state says, never this.
  virtual Mode mode() const = 0;
  virtual Standing standing() const = 0;
  // What this robot measures now is thrown away: its pair is planning (as in the seed).
  virtual bool discarding() const { return false; }
  // Messages for the mission (the node authenticated them and checked they are for this robot).
  virtual void on_directive(const wire::DirectiveMsg& d, hal::Nanos t) { (void)d, (void)t; }
  virtual void on_rm_directive(const wire::RmDirectiveMsg& d, hal::Nanos t) { (void)d, (void)t; }
  virtual void on_ack(int from, const wire::AckMsg& a) { (void)from, (void)a; }
  // What the mission adds to the node's state broadcast: the facts its teammates act on
  // (wire::StateFacts; none by default), an RM leader's centre, a graph robot's step.
  virtual void fill_state(wire::StateMsg& s) const { (void)s; }

 protected:
  explicit Mission(const MissionServices& s) : s_(s) {}
  const MissionConfig& config() const { return *s_.config; }
  const MissionLimits& limits() const { return s_.config->limits; }
  const Peer& partner() const { return s_.team->peer(s_.partner); }
  Vec2 here() const { return {s_.pose->x, s_.pose->y}; }
  void stand_still() { s_.drive->clear(); }
  hal::Nanos now() const { return s_.clock->now(); }
  hal::Nanos mission_time(std::int64_t ms) const { return start_ + ms * hal::kNanosPerMilli; }
  std::int64_t mission_ms(hal::Nanos t) const { return (t - start_) / hal::kNanosPerMilli; }
  // Whether `state` moved on: since_ restarts (at the clock's now, as the node's mode did).
  template <typename State>
  void change(State& state, State next) {
    if (next == state) return;
    state = next;
    since_ = now();
  }

  MissionServices s_;
  hal::Nanos start_ = 0;
  hal::Nanos since_ = 0;  // when the current state began (a retry pause can set it ahead)
  bool ended_ = false;
};

// A teammate's last state message says `fact` (a wire::StateFacts bit; one never heard: no).
inline bool says(const Peer& p, std::uint8_t fact) { return p.last_state >= 0 && (p.state.facts & fact) != 0; }

}  // namespace commap::firmware
