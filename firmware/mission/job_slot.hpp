// The one planning job a node has at a time: the loop (a mission) fills its inputs and posts it,
// a worker runs it (a robot's worker thread, or the simulator inline), and its results reach the
// loop at or after the time the worker names. The state is the handover: the loop touches the
// inputs and outputs only while the worker does not hold the job (kIdle, kReady).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "common/capacities.hpp"
#include "common/fixed_vector.hpp"
#include "common/vec2.hpp"
#include "firmware/mission/config.hpp"
#include "firmware/node_status.hpp"
#include "hal/clock.hpp"
#include "planning/path.hpp"
#include "planning/pm_planner.hpp"
#include "planning/rm_planner.hpp"

namespace commap::firmware {

enum class JobKind : std::uint8_t { kNone, kPlanPair, kPath, kPlanRegion };
enum class JobState : int { kIdle, kPosted, kRunning, kDone, kReady };

// The inputs and output of an RM leader's region job (JobKind::kPlanRegion).
struct RmJob {
  FixedVector<int, kMaxRmFollowers> follower_ids;   // the followers planned for, in order
  FixedVector<Vec2, kMaxRmFollowers> followers;     // their positions
  FixedVector<Vec2, kMaxTeam> other_centres;        // P_c, from the other leaders' states
  int waypoints = 2;                                // n_w for this group
  planning::RmPlan plan;
};

struct Job {
  JobKind kind = JobKind::kNone;
  std::uint32_t id = 0;
  // inputs
  Vec2 from{}, to{};                          // kPath: from the robot to `to`
  Vec2 leader{}, follower{};                  // kPlanPair: current positions
  std::size_t readings = 0;                   // kPlanPair, kPlanRegion: log entries to fit on
  std::size_t censored = 0;                   // ... and censored ones to add to the map
  FixedVector<planning::JointWaypoint, capacity::kMaxJointWaypoints> joint;  // kPlanPair: of the other pairs
  // outputs
  bool ok = false;
  planning::Path path;                        // kPath and, for the plans, the leader's path
  planning::PmPlan plan;
  RmJob rm;                                   // kPlanRegion's inputs and plan
  JobReport report;
};

class JobSlot {
 public:
  // `posted` counts every job posted (the node's counters.jobs).
  explicit JobSlot(std::uint64_t& posted) : posted_(&posted) {}

  // ---- the loop ----
  bool idle() const { return state() == JobState::kIdle; }
  // The job to fill, with a fresh id and kind, or null while one is posted, running or unread.
  Job* open(JobKind kind);
  // Hands the job opened to the worker.
  void post();
  // A path from `from` to `to`; false while the slot is busy.
  bool post_path(Vec2 from, Vec2 to);
  // The results, once they have reached the loop (then the slot is free again): call once per
  // mission period, before reading them.
  bool take_ready(hal::Nanos now);
  // The job holds a path to `to` (asked for it; ok says whether one was found).
  bool is_path_to(Vec2 to) const;
  Job& job() { return job_; }
  const Job& job() const { return job_; }

  // ---- the worker ----
  bool waiting() const { return state() == JobState::kPosted; }
  // Takes the posted job (false if there is none); finish() hands it back.
  bool start();
  void finish(const JobReport& r);
  // Its results reach the loop at or after ready_at (the simulator's modelled cost).
  void deliver(hal::Nanos ready_at);

 private:
  JobState state() const { return static_cast<JobState>(state_.load(std::memory_order_acquire)); }
  std::atomic<int> state_{static_cast<int>(JobState::kIdle)};
  std::atomic<hal::Nanos> ready_at_{0};
  std::uint32_t last_id_ = 0;
  std::uint64_t* posted_;
  Job job_;
};

}  // namespace commap::firmware
