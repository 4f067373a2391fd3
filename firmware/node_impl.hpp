// The inside of a Node (firmware/node.hpp), shared by the files that implement its parts:
// node.cpp (creation, the task table, inspection, the report), node_comms.cpp (radio: polls,
// replies, state, relay, directives), node_mission.cpp (the PM and RAND state machines, safety,
// path following) and node_jobs.cpp (the planning jobs the worker runs). Private to firmware/.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>

#include "common/capacities.hpp"
#include "common/fixed_vector.hpp"
#include "common/rng.hpp"
#include "estimation/comm_map.hpp"
#include "estimation/pose/dead_reckoning.hpp"
#include "firmware/drive/path_follower.hpp"
#include "firmware/loop/scheduler.hpp"
#include "firmware/node.hpp"
#include "firmware/node_rm.hpp"
#include "firmware/readings/reading_log.hpp"
#include "firmware/readings/wall_piece_lookup.hpp"
#include "firmware/wire/messages.hpp"
#include "planning/distance_field.hpp"
#include "planning/pm_planner.hpp"
#include "planning/rm_planner.hpp"

namespace commap::firmware {

inline constexpr hal::Nanos kSecond = hal::kNanosPerSecond;
inline hal::Nanos seconds(double s) { return static_cast<hal::Nanos>(s * 1e9); }

// What the node knows of a teammate, from its datagrams.
struct Peer {
  bool known = false;           // in the team
  hal::MacAddress mac{};
  Role role = Role::kSolo;
  hal::Nanos last_heard = -1;   // any authenticated datagram
  hal::Nanos last_state = -1;   // its last state message
  // Its last datagram that shows it hears us: a reply to our poll, an ack of our directive.
  hal::Nanos last_heard_us = -1;
  wire::StateMsg state;         // the last one
  bool summary_known = false;
  std::array<std::uint32_t, ReadingLog::kMaxTakers> holds_below{};  // its summary (and what we sent since)
  hal::Nanos summary_at = -1;  // when its last summary came
  // What we last broadcast it of each taker: a summary older than that send does not know it.
  std::array<std::uint32_t, ReadingLog::kMaxTakers> sent_below{};
  std::array<hal::Nanos, ReadingLog::kMaxTakers> sent_at{};
};

// The job the loop posts and the worker runs. The loop writes the inputs and reads the outputs
// only while the worker does not hold it (state kIdle / kReady); the state is the handover.
enum class JobKind : std::uint8_t { kNone, kPlanPair, kPath, kPlanRegion };
enum class JobState : int { kIdle, kPosted, kRunning, kDone, kReady };

struct Job {
  std::atomic<int> state{static_cast<int>(JobState::kIdle)};
  std::atomic<hal::Nanos> ready_at{0};
  JobKind kind = JobKind::kNone;
  std::uint32_t id = 0;
  // inputs
  Vec2 from{}, to{};                          // kPath: from the robot to `to`
  Vec2 leader{}, follower{};                  // kPlanPair: current positions
  std::size_t readings = 0;                   // kPlanPair: log entries to fit on
  std::size_t censored = 0;                   // ... and censored ones to add to the map
  FixedVector<planning::JointWaypoint, capacity::kMaxJointWaypoints> joint;  // of the other pairs
  // outputs
  bool ok = false;
  planning::Path path;                        // kPath and, for kPlanPair, the leader's path
  planning::PmPlan plan;
  RmJob rm;                                   // kPlanRegion's inputs and plan
  JobReport report;
};

struct Node::Impl {
  Impl(const MissionConfig& c, const Board& b, const World& w, const wire::TeamKey& k, std::span<const int> takers);

  // ---- set up once ----
  MissionConfig config;
  Board board;
  World world;
  wire::TeamKey key;
  const Member* self = nullptr;
  int partner = -1;
  double poll_period_s = 3.0;
  double d_min_m = 20.0;
  hal::Nanos mission_start = 0;
  hal::Nanos mission_end = 0;
  bool started = false;
  std::unique_ptr<Scheduler> scheduler;

  // ---- state ----
  Mode mode = Mode::kConnect;
  bool halted = false;
  NodeCounters counters;
  TimeSplit time_split;
  hal::Nanos last_split = -1;  // the mission period last accounted in time_split
  wire::WireCounters wire_counters;
  wire::ReplayWindow replay;
  std::uint64_t tx_seq = 1;
  std::array<Peer, ReadingLog::kMaxTakers> peers;
  ReadingLog log;
  std::uint32_t next_reading_seq = 0;
  std::uint32_t poll_id = 0;
  hal::Nanos next_poll = 0, next_state = 0, next_relay = 0;
  // The last poll until its reply window closes: who replied, and where this robot stood when
  // it sent it (the destination of the censored readings of those who did not).
  struct PendingPoll {
    std::uint32_t id = 0;
    hal::Nanos sent = 0;
    bool discard = false;
    bool open = false;        // the window has not been closed yet
    bool placed = false;      // this robot's pose was known when it sent the poll
    Vec2 at{};                // ... and this was it
    std::uint64_t replied = 0;  // bit per robot id (0..63)
  };
  PendingPoll pending_poll;
  // The censored readings taken (a ring of the last kCensoredPlacementsKept, for inspection).
  std::array<CensoredPlacement, Node::kCensoredPlacementsKept> censored_places{};
  std::uint64_t censored_placed = 0;

  // pose
  estimation::DeadReckoning dead_reckoning;
  std::array<OdometryReading, 64> odometry_buf{};
  Pose2 pose{};
  bool have_pose = false;
  bool pose_fresh = false;  // a pose this period that can be trusted (false: the pose is lost)
  // The pose is lost while the source has nothing fresh (the base down, the localiser silent),
  // and from a feedback gap that began while the base was driving until an external pose comes
  // (latched): the Kobuki kept its last setpoint through the gap and the motion in it was not
  // measured (firmware/README.md, "Pose lost"). Causes are static text.
  bool pose_latched = false;
  const char* pose_lost_cause = "";
  double pose_gap_s = 0.0;            // the latching gap's length
  std::int64_t last_sample_stamp = -1;
  bool moving_at_last_sample = false; // the setpoint the base held when the last sample came
  bool setpoint_moving = false;       // the last setpoint sent was not zero
  double travelled_m = 0.0;
  Pose2 last_travel_pose{};

  // driving
  PathFollower follower;
  hal::Nanos last_follow = 0;
  Command command;
  bool safety_stop = false;
  int watchdog_clear_ticks = 0;

  // mission
  std::uint32_t plan_id = 0;
  Vec2 target{}, backup{};
  hal::Nanos deadline = 0;
  hal::Nanos directive_sent = 0, directive_first = 0;
  wire::DirectiveMsg directive;  // the leader's current one (resent until acked)
  hal::Nanos directive_span = 0;  // its deadline from its sending: each copy moves it on
  bool directive_acked = false;
  bool driving_to_backup = false;
  // A PM leader in kBackup: where its current path goes (the backup, or where it looks for its
  // follower), since when it has stood, and how many searches it has made.
  Vec2 seek_to{};
  hal::Nanos still_since = 0;
  int searches = 0;
  hal::Nanos mode_since = 0;
  hal::Nanos last_leader = -1;   // follower: last datagram from the leader
  SplitMix64 rng;
  // Strategy::kGraph (node_mission_graph.cpp): the step of the route, and where it stands in it.
  std::uint16_t graph_step = 0;
  bool graph_path_posted = false, graph_polled = false;
  hal::Nanos graph_arrived = 0, graph_leave = 0;

  // the GP (leaders) and the job; the wall pieces of the map the robots are given, which the
  // map-aware GP learns an offset for (declared before the map: it keeps a pointer to them)
  std::unique_ptr<GridWallPieces> wall_pieces;
  std::unique_ptr<estimation::CommMap> map;
  std::unique_ptr<planning::PmPlanner> planner;
  std::unique_ptr<planning::RmPlanner> rm_planner;  // RM leaders
  RmState rm;
  std::unique_ptr<planning::DistanceField> field;
  Job job;
  std::array<estimation::LocationPair, planning::PmPlanner::kBatch> utility_pairs{};
  std::array<estimation::Reading, wire::kMaxBatchReadings> relay_buf{};

  void begin();  // the mission's time zero, at the first period
  // ---- tasks (node.cpp's table) ----
  void task_hal();
  // Every setpoint goes through here, so the node knows whether the base was left moving.
  void set_velocity(double v, double w, hal::Nanos t);
  void task_safety();
  void task_radio();
  void task_comms();
  void task_mission();
  void task_follow();

  // ---- comms (node_comms.cpp) ----
  bool send(const wire::Body& body);
  void on_message(const wire::Message& m, const hal::ReceivedDatagram& d);
  void on_reply(const wire::Message& m, const wire::ReplyMsg& r, hal::Nanos now);
  void on_readings(const wire::Message& m, const wire::ReadingsMsg& r);
  void send_state();
  void send_poll(hal::Nanos now);
  // The poll's window is over: every silent teammate whose place is known is a censored reading.
  void close_poll(hal::Nanos now);
  // This robot's reading (or censored reading) on src -> dst, walls counted on the map, logged
  // under its next sequence number; true if logged (a full log is counted).
  bool take_reading(Vec2 src, Vec2 dst, double rssi_dbm, bool censored, hal::Nanos now);
  void relay(hal::Nanos now, bool final_merge);
  bool connected(int peer, hal::Nanos now) const;
  // Connected both ways: heard, and it has shown it hears us within the last two polls (a link
  // can work one way only, and a directive needs both: it out, its ack back).
  bool two_way(int peer, hal::Nanos now) const;
  bool discarding() const;

  // ---- mission (node_mission.cpp) ----
  void set_mode(Mode m);
  // Adds the time since the last mission period to the bucket of what the robot does now.
  void account_time(hal::Nanos t);
  void mission_leader(hal::Nanos now);
  void mission_follower(hal::Nanos now);
  void mission_solo(hal::Nanos now);
  void mission_graph(hal::Nanos now);  // node_mission_graph.cpp
  void on_directive(const wire::DirectiveMsg& d, hal::Nanos now);
  void on_ack(const wire::AckMsg& a);
  bool post_path(Vec2 to);
  // PM step (6): to the backup; a leader out of touch there for long then looks for its follower.
  void begin_backup(hal::Nanos t);
  bool post_plan(hal::Nanos now);
  // The job's results when they have reached the loop (then the job is free again).
  bool job_ready(hal::Nanos now);
  void stand_still();
  hal::Nanos arrival_deadline(double travel_m, hal::Nanos now) const;

  // ---- RM (node_mission_rm.cpp) ----
  void mission_rm_leader(hal::Nanos now);
  void mission_rm_follower(hal::Nanos now);
  void on_rm_directive(const wire::RmDirectiveMsg& d, hal::Nanos now);
  void on_rm_ack(int from, const wire::AckMsg& a);
  bool post_region_plan(hal::Nanos now);
  bool rm_leg(bool ready);  // drives to `target`; true when there (or it cannot be reached)
  void rm_state(wire::StateMsg& s) const;  // what an RM leader adds to its state (its centre)
  // Algorithm 2 on the job's inputs, after the fit (the worker, from run_job).
  void plan_region(planning::UtilityFn utility, void* utility_ctx, planning::StopFn stop, void* stop_ctx, JobReport& r);

  // ---- jobs (node_jobs.cpp) ----
  JobReport run_job();
  bool compute_path(Vec2 from, Vec2 to, planning::Path& out);

  hal::Nanos now() const { return board.clock->now(); }
  double mission_s(hal::Nanos t) const { return static_cast<double>(t - mission_start) / 1e9; }
};

}  // namespace commap::firmware
