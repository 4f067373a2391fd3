// A robot's firmware: creation, the constant task table, the HAL and safety tasks, inspection
// and the report. The radio, the mission task and the jobs are in node_comms.cpp,
// node_mission.cpp and node_jobs.cpp (node_impl.hpp holds the state they share); the missions
// themselves in firmware/mission/.
#include "firmware/node.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <string>

#include "estimation/budget.hpp"
#include "firmware/node_impl.hpp"
#include "firmware/node_condition.hpp"
#include "firmware/node_status.hpp"

namespace commap::firmware {

namespace {

Node::Impl& self_of(void* ctx) { return *static_cast<Node::Impl*>(ctx); }

// The task table, in the order they run each period. Budgets are per run on a laptop core, with
// room for the odd interrupt or page fault counted in a run (the simulator's 6-robot mission
// saw one 75 us run of the safety task, whose p99 is under 1 us); the timing report shows how
// they are kept.
//   hal      read the base (feedback, odometry) and the pose
//   safety   bumper, cliff, wheel drop, the loop's watchdog: stop at once
//   radio    every datagram waiting: authenticate, decode, act (replies become readings)
//   comms    polls, state broadcast, relay of readings teammates lack
//   mission  the mission's state machine (PM, RM, RAND, graph); posts planning jobs to the worker
//   follow   path following: the velocity setpoint
constexpr TaskSpec kTasks[] = {
    {"hal", [](void* c) { self_of(c).task_hal(); }, 50, 400},
    {"safety", [](void* c) { self_of(c).task_safety(); }, 50, 200},
    {"radio", [](void* c) { self_of(c).task_radio(); }, 50, 1500},
    {"comms", [](void* c) { self_of(c).task_comms(); }, 10, 1500},
    {"mission", [](void* c) { self_of(c).task_mission(); }, 10, 300},
    {"follow", [](void* c) { self_of(c).task_follow(); }, 50, 200},
};

estimation::DeadReckoningConfig dead_reckoning_config() { return {}; }

}  // namespace

const char* to_string(Mode m) {
  switch (m) {
    case Mode::kConnect: return "connect";
    case Mode::kPlanning: return "planning";
    case Mode::kDirective: return "directive";
    case Mode::kWaiting: return "waiting";
    case Mode::kDriving: return "driving";
    case Mode::kArrived: return "arrived";
    case Mode::kBackup: return "backup";
    case Mode::kStopped: return "stopped";
    case Mode::kFinished: return "finished";
    case Mode::kSafe: return "safe";
    case Mode::kSurvey: return "survey";
  }
  return "?";
}

Node::Impl::Impl(const MissionConfig& c, const Board& b, const World& w, const wire::TeamKey& k,
                 std::span<const int> takers)
    : config(c),
      board(b),
      world(w),
      key(k),
      log(takers),
      dead_reckoning(dead_reckoning_config(), PoseEstimate{c.start, {}, 0}),
      rng(c.seed * 0x9e3779b97f4a7c15ULL + static_cast<std::uint64_t>(c.self) + 1),
      jobs(counters.jobs) {
  FollowerConfig fc;
  fc.cruise_m_s = c.limits.cruise_m_s;
  fc.max_turn_rad_s = c.limits.max_turn_rad_s;
  fc.arrive_radius_m = c.limits.arrive_radius_m;
  follower = PathFollower(fc);
  pose = c.start;
  last_travel_pose = c.start;
}

Result<std::unique_ptr<Node>> Node::create(const MissionConfig& config, const Board& board, const World& world,
                                           const wire::TeamKey& key) {
  if (Status s = check(config); !s) return s.error();
  if (board.clock == nullptr || board.base == nullptr || board.rssi == nullptr || board.radio == nullptr)
    return Error{"the board lacks a clock, base, RSSI source or radio"};
  if (world.grid == nullptr || world.free_space == nullptr || world.travel == nullptr)
    return Error{"the world lacks its grid, free space or travel table"};
  if (Status st = planning::DistanceField::check(*world.free_space); !st) return st.error();
  if (board.radio->self_id() != config.self)
    return Error{"the radio sends as robot " + std::to_string(board.radio->self_id()) + ", the config says " +
                 std::to_string(config.self)};
  FixedVector<int, kMaxTeam> ids;
  for (const Member& m : config.team.members) (void)ids.push_back(m.id);
  auto impl = std::make_unique<Impl>(config, board, world, key, ids.span());
  Impl& s = *impl;
  s.self = s.config.team.find(config.self);
  s.partner = s.self->partner;
  for (const Member& m : config.team.members) {
    Peer& p = s.peers[static_cast<std::size_t>(m.id)];
    p.known = true;
    p.mac = m.mac;
    p.role = m.role;
  }
  const std::size_t n = config.team.members.size();
  s.poll_period_s = config.limits.poll_period_s > 0 ? config.limits.poll_period_s : seed_poll_period_s(n, config.strategy);
  s.d_min_m = config.limits.d_min_m > 0 ? config.limits.d_min_m : seed_d_min_m(n);
  s.field = std::make_unique<planning::DistanceField>(*world.free_space);
  if (s.self->role == Role::kLeader) {
    s.map = estimation::CommMap::create(config.model);
    // The same model as the simulator's merged map: the map-aware mean learns a loss per wall
    // piece of the known map (estimation/README.md, "Wall pieces").
    if (config.model.mean == estimation::MeanKind::kMapAware && config.model.wall_offsets) {
      s.wall_pieces = std::make_unique<GridWallPieces>(*world.grid);
      s.map->set_wall_pieces(s.wall_pieces.get());
    }
    s.planner = std::make_unique<planning::PmPlanner>(*world.grid, *world.free_space, *world.travel);
    if (config.strategy == Strategy::kRm)
      s.rm_planner = std::make_unique<planning::RmPlanner>(*world.grid, *world.free_space, *world.travel, *s.planner);
  }
  s.choose_mission();
  s.scheduler = std::make_unique<Scheduler>(std::span<const TaskSpec>(kTasks), SchedulerConfig{}, *board.clock, &s);
  if (board.timer != nullptr) s.scheduler->set_timer(board.timer);
  return std::unique_ptr<Node>(new Node(std::move(impl)));
}

Node::Node(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Node::~Node() = default;

void Node::Impl::begin() {
  Impl& s = *this;
  if (!s.started) {
    s.started = true;
    s.mission_start = s.now();
    s.mission_end = s.mission_start + seconds(s.config.limits.minutes * 60.0);
    s.mission->enter(s.mission_start);
    // Robots that start together do not all poll at once: spread the first polls over a period.
    s.next_poll = s.mission_start + seconds(s.poll_period_s * (0.2 + 0.6 * s.rng.uniform()));
    s.next_state = s.mission_start;
    s.next_relay = s.mission_start + seconds(0.5 + 0.5 * s.rng.uniform());
    s.last_follow = s.mission_start;
  }
}

void Node::run_due() {
  impl_->begin();
  impl_->scheduler->run_due();
}

void Node::tick() {
  impl_->begin();
  impl_->scheduler->tick();
}

void Node::halt() {
  Impl& s = *impl_;
  s.halted = true;
  s.follower.clear();
  s.set_velocity(0.0, 0.0, s.now());
  s.end_mission();
}

bool Node::job_waiting() const { return impl_->jobs.waiting(); }

JobReport Node::run_job() {
  Impl& s = *impl_;
  if (!s.jobs.start()) return {};
  const JobReport r = s.run_job();
  s.jobs.finish(r);
  return r;
}

void Node::job_done(hal::Nanos ready_at) { impl_->jobs.deliver(ready_at); }

int Node::id() const { return impl_->config.self; }
Role Node::role() const { return impl_->self->role; }
Mode Node::mode() const { return impl_->mode(); }
Pose2 Node::pose() const { return impl_->pose; }
bool Node::pose_lost() const { return impl_->have_pose && !impl_->pose_fresh; }
const char* Node::pose_lost_cause() const { return pose_lost() ? impl_->pose_lost_cause : ""; }
const planning::Path& Node::path() const { return impl_->follower.path(); }
std::span<const estimation::Reading> Node::readings() const { return impl_->log.readings(); }
std::span<const estimation::Reading> Node::censored() const { return impl_->log.censored(); }
std::uint64_t Node::censored_placements() const { return impl_->censored_placed; }
const CensoredPlacement& Node::censored_placement(std::uint64_t k) const {
  return impl_->censored_places[static_cast<std::size_t>(k % kCensoredPlacementsKept)];
}
double Node::distance_m() const { return impl_->travelled_m; }
const NodeCounters& Node::counters() const { return impl_->counters; }
const TimeSplit& Node::time_split() const { return impl_->time_split; }
const wire::WireCounters& Node::wire_counters() const { return impl_->wire_counters; }
const Scheduler& Node::scheduler() const { return *impl_->scheduler; }
const estimation::CommMap* Node::map() const { return impl_->map.get(); }
const estimation::CommMap* Node::refit_final_map(std::uint32_t evaluations) {
  Impl& s = *impl_;
  if (s.map == nullptr) return nullptr;
  (void)s.map->merge(s.log.readings());
  (void)s.map->merge(s.log.censored());
  if (!s.map->fit(estimation::EvaluationBudget(evaluations)).fitted) return nullptr;
  return s.map.get();
}

void Node::write_report(std::FILE* out) const {
  const Impl& s = *impl_;
  char buf[4096];
  s.scheduler->report(buf);
  const hal::BaseState& b = s.board.base->state();
  // The mode says what the robot does: "base down" or "pose lost" (with the cause) before the
  // mission's step, which goes on being what it was (the robot stands meanwhile).
  std::fprintf(out, "robot %d (%s, %s): mode ", s.config.self, to_string(s.self->role), to_string(s.config.strategy));
  switch (condition_of(b, s.have_pose && !s.pose_fresh)) {
    case Condition::kNominal: std::fprintf(out, "%s", to_string(s.mode())); break;
    case Condition::kBaseDown:
      std::fprintf(out, "base down (mission step %s), BASE DOWN: %s", to_string(s.mode()), b.status);
      break;
    case Condition::kPoseLost:
      std::fprintf(out, "pose lost (mission step %s), POSE LOST: %s", to_string(s.mode()), s.pose_lost_cause);
      break;
  }
  std::fprintf(out, ", %zu readings, %zu censored, %.1f m travelled\n", s.log.size(), s.log.censored_size(),
               s.travelled_m);
  std::fputs(buf, out);
  const NodeCounters& c = s.counters;
  std::fprintf(out,
               "counters: polls %" PRIu64 ", replies %" PRIu64 ", readings taken %" PRIu64 ", discarded while planning %" PRIu64
               ", relayed in %" PRIu64 ", duplicates %" PRIu64 ", log full %" PRIu64 "\n"
               "          censored: own %" PRIu64 ", from teammates %" PRIu64 ", discarded while planning %" PRIu64
               " (placed still %" PRIu64 ", on path %" PRIu64 "), teammate's place unknown %" PRIu64 ", replies lost %" PRIu64 "\n"
               "          plans %" PRIu64 ", destinations %" PRIu64 ", configurations %" PRIu64 ", replans connected %" PRIu64 ", backups %" PRIu64 ", deadlines missed %" PRIu64
               ", directives %" PRIu64 " (acked %" PRIu64 ", resent %" PRIu64 ", given up %" PRIu64 ", acks late %" PRIu64 ", stale %" PRIu64
               "), partner searches %" PRIu64 ", backup holds %" PRIu64 ", leader silences %" PRIu64 ", follower silences %" PRIu64 ", safety stops %" PRIu64 ", jobs %" PRIu64 ", send failures %" PRIu64 "\n",
               c.polls_sent, c.replies_sent, c.readings_taken, c.readings_discarded, c.readings_relayed_in, c.readings_duplicate,
               c.readings_full, c.censored_taken, c.censored_relayed_in, c.censored_discarded, c.censored_still,
               c.censored_on_path, c.censored_unplaced,
               c.replies_lost, c.plans, c.destinations, c.configurations, c.replans_connected, c.backups_taken, c.deadlines_missed, c.directives_sent,
               c.directives_acked, c.directives_resent, c.directives_given_up, c.acks_late, c.directives_stale, c.partner_searches, c.backup_holds, c.leader_silences, c.follower_silences,
               c.safety_stops, c.jobs, c.send_failures);
  const TimeSplit& ts = s.time_split;
  std::fprintf(out,
               "time: driving %.1f s, planning %.1f s, waiting for the teammate %.1f s, at the backup %.1f s, "
               "safety stop %.1f s, no pose %.1f s\n",
               ts.driving_s, ts.planning_s, ts.waiting_partner_s, ts.at_backup_s, ts.safety_s, ts.no_pose_s);
  std::fprintf(out,
               "pose: lost %" PRIu64 ", back %" PRIu64 ", replies heard while lost (no reading) %" PRIu64
               ", polls not answered while lost %" PRIu64 "%s",
               c.pose_lost, c.pose_back, c.readings_pose_lost, c.replies_withheld, s.pose_latched ? "; " : "\n");
  if (s.pose_latched) std::fprintf(out, "lost after a %.1f s feedback gap while driving, until an external pose\n", s.pose_gap_s);
  std::fprintf(out, "wire: accepted %" PRIu64, s.wire_counters.accepted);
  for (std::size_t i = 0; i < s.wire_counters.rejected.size(); ++i)
    if (s.wire_counters.rejected[i] != 0)
      std::fprintf(out, ", %s %" PRIu64, wire::to_string(static_cast<wire::DecodeError>(i)), s.wire_counters.rejected[i]);
  std::fputc('\n', out);
  // Every datagram the radio dropped before the wire layer saw it, by layer.
  const hal::RadioCounters& rc = s.board.radio->counters();
  std::fprintf(out,
               "radio: sent %" PRIu64 ", received %" PRIu64 "; dropped: receive queue full (kernel) %" PRIu64
               ", not a radio frame %" PRIu64 ", oversize %" PRIu64 ", own %" PRIu64 "; send: too large %" PRIu64
               ", would block %" PRIu64 ", errors %" PRIu64 "\n",
               rc.sent, rc.received, rc.queue_full, rc.malformed, rc.truncated, rc.own, rc.too_large, rc.would_block,
               rc.errors);
  // The RSSI source's own datagrams (the signal feed's UDP, nl80211's netlink replies).
  const hal::RssiSourceDrops d = s.board.rssi->drops();
  std::fprintf(out,
               "rssi: accepted %" PRIu64 "; dropped: receive queue full (kernel) %" PRIu64 ", malformed %" PRIu64
               ", oversize %" PRIu64 ", peers beyond the table %" PRIu64 ", errors %" PRIu64 "\n",
               d.accepted, d.queue_full, d.malformed, d.truncated, d.table_full, d.errors);
  if (s.board.pose != nullptr) {
    const hal::PoseSourceDrops p = s.board.pose->drops();
    std::fprintf(out,
                 "pose source: accepted %" PRIu64 "; dropped: receive queue full (kernel) %" PRIu64 ", oversize %" PRIu64
                 ", malformed %" PRIu64 ", for another robot %" PRIu64 ", out of order %" PRIu64 ", errors %" PRIu64 "\n",
                 p.accepted, p.queue_full, p.oversize, p.malformed, p.other_robot, p.out_of_order, p.errors);
  }
  if (b.status[0] != '\0') std::fprintf(out, "base: %s\n", b.status);
}

// ---- the HAL and safety tasks ----

void Node::Impl::set_velocity(double v, double w, hal::Nanos t) {
  board.base->set_velocity(v, w, t);
  setpoint_moving = v != 0.0 || w != 0.0;
}

void Node::Impl::task_hal() {
  const hal::Nanos t = now();
  board.base->poll(t);
  const std::size_t n = board.base->take_odometry(odometry_buf);
  for (std::size_t i = 0; i < n; ++i) {
    const OdometryReading& r = odometry_buf[i];
    // A new reference after the first (a reconnect, feedback back after a silence the driver
    // cannot bridge: hal/README.md, "Base driver", or a step the odometry cannot read because its
    // counters may have wrapped) while the base held a moving setpoint: it drove on, blind, and
    // the counters cannot say how far (they may have wrapped, or restarted).
    const std::uint64_t unbridged = dead_reckoning.odometry().unbridged_gaps();
    (void)dead_reckoning.update(r);
    const bool new_reference = r.rebase || dead_reckoning.odometry().unbridged_gaps() != unbridged;
    if (new_reference && last_sample_stamp >= 0 && moving_at_last_sample && !pose_latched) {
      pose_latched = true;
      pose_gap_s = static_cast<double>(r.stamp - last_sample_stamp) / 1e9;
      pose_lost_cause = "a feedback gap while the base drove (it kept its last setpoint; the motion was not measured)";
    }
    last_sample_stamp = r.stamp;
    moving_at_last_sample = setpoint_moving;
  }
  std::optional<PoseEstimate> p;
  if (board.pose != nullptr) p = board.pose->pose(t);
  // A localiser's pose is absolute: it ends a latched loss (the recovery; dead reckoning alone has none).
  if (p && pose_latched) pose_latched = false;
  if (!p && !pose_latched) p = dead_reckoning.pose(t);
  const bool fresh = p.has_value();
  if (have_pose && fresh != pose_fresh) {
    if (fresh) {
      ++counters.pose_back;
    } else {
      ++counters.pose_lost;
      if (!pose_latched) {
        pose_lost_cause = board.pose != nullptr ? "no pose from the localiser or the base"
                                                : "no odometry from the base (serial port or feedback down)";
      }
    }
  }
  pose_fresh = fresh;
  if (p) {
    pose = static_cast<const Pose2&>(*p);
    have_pose = true;
    const double step = std::hypot(pose.x - last_travel_pose.x, pose.y - last_travel_pose.y);
    // The travelled distance counts motion, not the jitter of an external localiser.
    if (step >= 0.05) {
      travelled_m += step;
      last_travel_pose = pose;
    }
  }
}

void Node::Impl::task_safety() {
  const hal::BaseState& b = board.base->state();
  const bool hazard = b.bumper != 0 || b.cliff != 0 || b.wheel_drop != 0;
  bool stop = hazard || halted;
  if (scheduler->watchdog_tripped()) {
    stop = true;
    // Clear the watchdog after a second of punctual periods.
    if (scheduler->loop_stats().runs() > 0 && ++watchdog_clear_ticks >= 50) {
      scheduler->reset_watchdog();
      watchdog_clear_ticks = 0;
    }
  } else {
    watchdog_clear_ticks = 0;
  }
  if (stop && !safety_stop && !halted) ++counters.safety_stops;
  safety_stop = stop;
  if (stop) set_velocity(0.0, 0.0, now());
}

void Node::Impl::task_follow() {
  const hal::Nanos t = now();
  const double dt = static_cast<double>(t - last_follow) / 1e9;
  last_follow = t;
  // Lost, the robot stands: it would drive on a pose that is not where it is.
  if (safety_stop || halted || !have_pose || !pose_fresh) {
    set_velocity(0.0, 0.0, t);
    return;
  }
  command = follower.update(pose, dt);
  set_velocity(command.v, command.w, t);
}

}  // namespace commap::firmware
