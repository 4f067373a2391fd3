// commap-sim's lockstep loop: N firmware::Node instances on the fleet's simulated boards, one
// virtual clock, stepped at the loop's 20 ms period. Per step: the clock and every emulator
// advance 20 ms, kills due are applied (Node::halt()), every live node's run_due() runs in robot
// order, then each live node's posted job runs at once and its results are handed back after
// the cost model's virtual time (job_done(now + cost)). Every 30 s of mission time the team map
// merges every live node's readings, is refitted and scored (a metrics row). Everything is
// sized in create(); step() and run() never allocate. The only file of the simulator that
// needs a linked Node (with main.cpp).
#pragma once

#include "hal/linux/thread_cpu_clock.hpp"

#include <csignal>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "firmware/node.hpp"
#include "planning/travel_table.hpp"
#include "tools/commap-sim/cost_model.hpp"
#include "tools/commap-sim/metrics.hpp"
#include "tools/commap-sim/options.hpp"
#include "tools/commap-sim/outputs.hpp"
#include "tools/commap-sim/sim_board.hpp"
#include "tools/commap-sim/sim_world.hpp"

namespace commap::sim {

inline constexpr hal::Nanos kStep = 20 * hal::kNanosPerMilli;           // the firmware loop's period
inline constexpr hal::Nanos kSamplePeriod = 30 * hal::kNanosPerSecond;  // a metrics row
inline constexpr hal::Nanos kTrajectoryPeriod = hal::kNanosPerSecond;   // a trajectory point
// After the mission time the nodes run their final merge; the simulation runs this much longer
// so that it can complete before the final map is scored.
inline constexpr hal::Nanos kFinalMergeGrace = 10 * hal::kNanosPerSecond;

// One robot's mission configuration in a simulated team (ids 0..N-1; PM pairs (0,1), (2,3)...).
firmware::MissionConfig mission_config(const SimOptions& o, const SimWorld& w, int robot);
// The simulated team's key, derived from the seed (the wire protocol still signs everything).
firmware::wire::TeamKey team_key(std::uint64_t seed);

class Simulation {
 public:
  // Builds the travel table, the fleet, the nodes and the team map, or an Error naming what
  // could not be built.
  static Result<std::unique_ptr<Simulation>> create(const SimOptions& o, const SimWorld& world);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // One 20 ms step; false once the mission (and its final-merge grace) is over.
  bool step();
  // Runs every step left, printing progress on `progress` (null: none).
  // Returns false when *stop became non-zero (a Ctrl-C) before the mission's end.
  bool run(std::FILE* progress, const volatile std::sig_atomic_t* stop = nullptr);
  // The final merge, refit and score (the last metrics row); call once, after run().
  void finish();

  hal::Nanos now() const { return fleet_->clock().now(); }
  hal::Nanos end() const { return end_; }
  int robots() const { return static_cast<int>(nodes_.size()); }
  firmware::Node& node(int i) { return *nodes_[static_cast<std::size_t>(i)]; }
  bool killed(int i) const { return killed_[static_cast<std::size_t>(i)]; }
  const SimFleet& fleet() const { return *fleet_; }
  TeamMap& team_map() { return *team_; }
  const std::vector<MetricsRow>& rows() const { return rows_; }
  const std::vector<std::vector<Vec2>>& trajectories() const { return trajectories_; }
  // Each trajectory point's heading (radians), in the same order.
  const std::vector<std::vector<double>>& headings() const { return headings_; }
  // Seconds robot i's true pose has spent outside the free space.
  double off_free_space_s(int i) const;
  std::uint64_t jobs() const { return jobs_; }
  std::uint64_t steps() const { return steps_; }
  double last_fit_wall_s() const { return last_fit_wall_s_; }
  // Everything summary.json holds but the run's wall time.
  RunSummary summary() const;

 private:
  Simulation(const SimOptions& o, const SimWorld& world);
  void sample();  // merge, refit, score: one metrics row
  void print_progress(std::FILE* out, bool final_line);
  double mean_distance() const;

  SimOptions options_;
  const SimWorld& world_;
  CostModel cost_;
  // Times the nodes' tasks and jobs in this thread's CPU time (their timing reports, jobs_wall_s):
  // measured only, never fed back into the missions.
  hal::ThreadCpuClock timer_;
  std::unique_ptr<planning::TravelTable> travel_;
  std::unique_ptr<SimFleet> fleet_;
  std::vector<std::unique_ptr<firmware::Node>> nodes_;
  std::vector<bool> killed_;
  std::vector<hal::Nanos> kill_at_;  // -1: never
  std::vector<std::uint64_t> robot_jobs_;
  std::vector<double> robot_job_modelled_s_, robot_job_wall_s_;
  std::vector<std::uint64_t> off_free_steps_;  // steps with the true pose outside the free space
  std::unique_ptr<TeamMap> team_;
  std::vector<MetricsRow> rows_;
  std::vector<std::vector<Vec2>> trajectories_;
  std::vector<std::vector<double>> headings_;
  hal::Nanos end_ = 0;
  hal::Nanos next_sample_ = kSamplePeriod;
  hal::Nanos next_point_ = kTrajectoryPeriod;
  std::uint64_t jobs_ = 0, steps_ = 0;
  double last_fit_s_ = 0.0, last_fit_wall_s_ = 0.0;
  Evaluation last_eval_;
  bool tty_ = false;
  double wall_start_ = 0.0;
  hal::Nanos next_progress_ = 0;
};

// The whole program after parsing: loads the world, runs, writes the outputs. Returns the exit
// code.
int run_simulation(const SimOptions& o);

}  // namespace commap::sim
