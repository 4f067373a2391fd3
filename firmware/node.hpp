// One robot's firmware: the mission (PM, RM, RAND, graph; firmware/mission/) over the HAL, run by a
// constant task table at 50 Hz (firmware/loop/). The real binary (firmware/main.cpp) runs one
// Node on the real HAL; the simulator (tools/commap-sim) runs N of them over simulated boards
// in lockstep virtual time. Everything is sized in create(); after it the loop never allocates.
//
// Planning work (a leader's GP refit and PM plan, any robot's path to a new destination) is a
// job the loop posts and a worker runs: the real binary's worker thread, or the simulator, which
// runs it at once and charges its cost to virtual time (job_done(ready_at)). The loop keeps its
// rate meanwhile; the robot stands still, and a planning leader's pair discards the readings it
// takes (as in the seed).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>

#include "common/pose.hpp"
#include "common/result.hpp"
#include "estimation/types.hpp"
#include "firmware/loop/scheduler.hpp"
#include "firmware/mission/config.hpp"
#include "firmware/node_status.hpp"
#include "firmware/wire/auth.hpp"
#include "firmware/wire/messages.hpp"
#include "hal/clock.hpp"
#include "hal/motor_base.hpp"
#include "hal/pose_source.hpp"
#include "hal/radio.hpp"
#include "hal/rssi_source.hpp"
#include "planning/free_space.hpp"
#include "planning/occupancy_grid.hpp"
#include "planning/path.hpp"
#include "planning/travel_table.hpp"

namespace commap::estimation { class CommMap; }

namespace commap::firmware {

// The HAL one robot runs on. All must outlive the Node.
struct Board {
  hal::Clock* clock = nullptr;
  hal::MotorBase* base = nullptr;
  hal::RssiSource* rssi = nullptr;
  hal::Radio* radio = nullptr;
  hal::PoseSource* pose = nullptr;  // an external localiser; null: dead reckoning from the base
  // Times the tasks (null: the clock). The simulator schedules in virtual time and times in real
  // time, so its timing report shows what the tasks cost.
  const hal::Clock* timer = nullptr;
};

// The map the planners use, read-only (the simulator's robots share one).
struct World {
  const planning::OccupancyGrid* grid = nullptr;
  const planning::FreeSpace* free_space = nullptr;
  const planning::TravelTable* travel = nullptr;
};

// How a censored reading's source (the silent teammate's position at the poll) was found.
enum class CensoredPlace : std::uint8_t {
  kDirect,  // its last state, at most 3 s before the poll
  kStill,   // its last state said it stood still: that pose
  kPath,    // its last state's path, walked at cruise speed from that pose
};

// One censored reading this robot took, for inspection (tests measure the placement's error).
struct CensoredPlacement {
  int peer = -1;            // the silent teammate
  hal::Nanos poll_at = 0;   // when the poll was sent
  Vec2 src{};               // where the teammate was taken to be then
  CensoredPlace how = CensoredPlace::kDirect;
};

class Node {
 public:
  // Checks the config against the team and the world; sizes every buffer for the mission.
  static Result<std::unique_ptr<Node>> create(const MissionConfig& config, const Board& board,
                                              const World& world, const wire::TeamKey& key);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  // ---- the loop ----
  void run_due();   // one loop period's due tasks, no sleep (simulator)
  void tick();      // run_due, then sleep until the next period (real binary)
  // Stops the base and the mission for good (the simulator's --kill; SIGTERM on a robot).
  void halt();

  // ---- the worker ----
  bool job_waiting() const;
  JobReport run_job();                // runs the posted job on the calling thread
  void job_done(hal::Nanos ready_at); // its results reach the loop at or after ready_at

  // ---- inspection ----
  int id() const;
  Role role() const;
  Mode mode() const;
  Pose2 pose() const;                                 // the estimate the mission drives on
  // The pose is lost (no reading is taken or given, the base stands) and why, in static text.
  bool pose_lost() const;
  const char* pose_lost_cause() const;
  const planning::Path& path() const;                 // the current path (empty when standing)
  std::span<const estimation::Reading> readings() const;  // every reading with a signal this robot holds
  std::span<const estimation::Reading> censored() const;  // every censored reading it holds (polls without a reply)
  double distance_m() const;                          // travelled, from odometry
  const NodeCounters& counters() const;
  const TimeSplit& time_split() const;
  const wire::WireCounters& wire_counters() const;
  const Scheduler& scheduler() const;
  const estimation::CommMap* map() const;             // leaders' GP; null for others
  // The censored readings this robot took, counted from 0: placement k (k < this count) is
  // kept while k + kCensoredPlacementsKept >= the count.
  static constexpr std::size_t kCensoredPlacementsKept = 64;
  std::uint64_t censored_placements() const;
  const CensoredPlacement& censored_placement(std::uint64_t k) const;
  // A leader's final map: its own GP, given every reading the robot holds (after the final
  // merge) and refitted in place with `evaluations` bound evaluations; null for others, or
  // when the fit fails. Call only when the worker is stopped (the GP is the job's).
  const estimation::CommMap* refit_final_map(std::uint32_t evaluations);
  // The timing report and counters, as text (SIGUSR1 and exit on a robot, --timing-report).
  void write_report(std::FILE* out) const;

  // The state behind it (firmware/node_impl.hpp): named here so the firmware's own files can
  // reach it; nothing outside firmware/ includes that header.
  struct Impl;

 private:
  explicit Node(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace commap::firmware
