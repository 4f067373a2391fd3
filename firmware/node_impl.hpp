// The inside of a Node (firmware/node.hpp), shared by the files that implement its parts:
// node.cpp (creation, the task table, inspection, the report), node_comms.cpp (radio: polls,
// replies, state, relay, and the TeamLink the missions use), node_mission.cpp (the mission task:
// the mission chosen at creation, the time split) and node_jobs.cpp (the planning jobs the
// worker runs). The missions themselves are in firmware/mission/. Private to firmware/.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <variant>

#include "common/capacities.hpp"
#include "common/fixed_vector.hpp"
#include "common/rng.hpp"
#include "estimation/comm_map.hpp"
#include "estimation/pose/dead_reckoning.hpp"
#include "firmware/drive/path_follower.hpp"
#include "firmware/loop/scheduler.hpp"
#include "firmware/node.hpp"
#include "firmware/comms/peer.hpp"
#include "firmware/comms/team_link.hpp"
#include "firmware/mission/graph_mission.hpp"
#include "firmware/mission/job_slot.hpp"
#include "firmware/mission/mission.hpp"
#include "firmware/mission/pm_follower.hpp"
#include "firmware/mission/pm_leader.hpp"
#include "firmware/mission/rand_walk.hpp"
#include "firmware/mission/rm_follower.hpp"
#include "firmware/mission/rm_leader.hpp"
#include "firmware/readings/reading_log.hpp"
#include "firmware/readings/wall_piece_lookup.hpp"
#include "firmware/wire/messages.hpp"
#include "planning/distance_field.hpp"
#include "planning/pm_planner.hpp"
#include "planning/rm_planner.hpp"

namespace commap::firmware {

// The mission, in fixed storage: one of these, chosen at creation (none until then).
using MissionSlot = std::variant<std::monostate, PmLeader, PmFollower, RmLeader, RmFollower, RandWalk, GraphMission>;

struct Node::Impl final : TeamLink {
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
  hal::Nanos next_probe = 0;  // the earliest next probe (TeamLink::probe)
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
  SplitMix64 rng;
  JobSlot jobs;
  MissionSlot mission_slot;
  Mission* mission = nullptr;  // in mission_slot
  bool finished = false;       // the mission time is over: the final merge

  // the GP and planners (leaders) the worker runs; the wall pieces of the map the robots are given, which the
  // map-aware GP learns an offset for (declared before the map: it keeps a pointer to them)
  std::unique_ptr<GridWallPieces> wall_pieces;
  std::unique_ptr<estimation::CommMap> map;
  std::unique_ptr<planning::PmPlanner> planner;
  std::unique_ptr<planning::RmPlanner> rm_planner;  // RM leaders
  std::unique_ptr<planning::DistanceField> field;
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
  bool discarding() const;
  // ---- the missions' TeamLink ----
  bool send(const wire::Body& body) override;
  bool connected(int peer, hal::Nanos now) const override;
  bool two_way(int peer, hal::Nanos now) const override;
  bool hears_us_now(int peer, hal::Nanos now) const override;
  void probe(int peer, hal::Nanos now) override;
  const Peer& peer(int id) const override;
  void poll_now(hal::Nanos t) override { send_poll(t); }

  // ---- mission (node_mission.cpp) ----
  // The mission for this robot's strategy and role, placed in mission_slot.
  void choose_mission();
  Mode mode() const;  // the mission's, or stopped / finished
  // Adds the time since the last mission period to the bucket of what the robot does now.
  void account_time(hal::Nanos t);
  void end_mission();

  // ---- jobs (node_jobs.cpp) ----
  JobReport run_job();
  // Algorithm 2 on the job's inputs, after the fit.
  void plan_region(planning::UtilityFn utility, void* utility_ctx, planning::StopFn stop, void* stop_ctx, JobReport& r);
  bool compute_path(Vec2 from, Vec2 to, planning::Path& out);

  hal::Nanos now() const { return board.clock->now(); }
  double mission_s(hal::Nanos t) const { return static_cast<double>(t - mission_start) / 1e9; }
};

}  // namespace commap::firmware
