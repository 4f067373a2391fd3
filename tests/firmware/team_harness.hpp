// A team of Nodes over the simulated board, for the firmware's integration tests: per robot a
// Kobuki emulator behind the real driver, a fake RSSI source and a radio on one medium whose
// links follow the seed's signal model between the emulators' true poses; one virtual clock;
// lockstep 20 ms steps; jobs run inline at a fixed virtual cost.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "firmware/node.hpp"
#include "hal/fake/fake_rssi.hpp"
#include "hal/fake/kobuki_emulator.hpp"
#include "hal/fake/kobuki_emulator_pipe.hpp"
#include "hal/fake/radio_medium.hpp"
#include "hal/fake/signal_model.hpp"
#include "hal/fake/virtual_clock.hpp"
#include "hal/kobuki/kobuki_base.hpp"
#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/thread_cpu_clock.hpp"
#include "planning/free_space.hpp"
#include "planning/map_loader.hpp"
#include "planning/travel_table.hpp"

namespace commap::firmware::testing {

struct TeamOptions {
  const char* env = "office";
  int robots = 2;
  Strategy strategy = Strategy::kPm;
  int group = 0;             // RM: robots per group (robots 0, group, ... lead); 0: the whole team
  double minutes = 5.0;
  std::uint64_t seed = 1;
  double loss = 0.0;
  double delay_min_s = 0.001, delay_max_s = 0.001;  // each datagram's delivery delay, uniform
  double job_cost_s = 0.5;   // virtual time a plan job takes
  double path_cost_s = 0.05;
  double range_m = 0.0;      // links only between robots at most this far apart (0: no limit)
  bool ideal_links = false;  // every datagram arrives (a signal below the cutoff reads as the cutoff)
  std::uint32_t fit_evaluations = 6;
  int candidates = 2000;
  hal::fake::KobukiFaults faults;
};

class Team {
 public:
  explicit Team(const TeamOptions& options);
  ~Team();
  // One 20 ms period for everyone.
  void step();
  void run_seconds(double s);
  int size() const { return static_cast<int>(robots_.size()); }
  Node& node(int i) { return *robots_[static_cast<std::size_t>(i)]->node; }
  hal::fake::KobukiEmulator& emulator(int i) { return robots_[static_cast<std::size_t>(i)]->emu; }
  Pose2 true_pose(int i) const;
  hal::VirtualClock& clock() { return clock_; }
  hal::fake::RadioMedium& medium() { return *medium_; }
  const planning::OccupancyGrid& grid() const { return map_.grid; }
  // Stops robot i for good (the simulator's --kill).
  void kill(int i);
  bool killed(int i) const { return robots_[static_cast<std::size_t>(i)]->killed; }
  // Robot i's firmware does not run while on (a stopped process: SIGSTOP); its base goes on.
  void set_paused(int i, bool on) { robots_[static_cast<std::size_t>(i)]->paused = on; }
  // Robot i's serial link (unplug() / replug() the cable).
  hal::fake::KobukiEmulatorPipe& pipe(int i) { return robots_[static_cast<std::size_t>(i)]->pipe; }
  // No link anywhere while on (every datagram is out of range).
  void set_blackout(bool on) { blackout_ = on; }
  // Robot i out of everyone's range while on (it hears no one, no one hears it).
  void set_out_of_range(int i, bool on) { out_of_range_[static_cast<std::size_t>(i)] = on; }

 private:
  struct Links final : hal::LinkModel {
    Team* team;
    explicit Links(Team* t) : team(t) {}
    std::optional<double> signal_dbm(int from, int to) const override;
  };
  struct Robot {
    explicit Robot(const hal::fake::KobukiEmulatorConfig& c) : emu(c), pipe(emu), base(pipe) {}
    hal::fake::KobukiEmulator emu;
    hal::fake::KobukiEmulatorPipe pipe;
    hal::kobuki::KobukiBase base;
    std::unique_ptr<hal::fake::FakeRssiSource> rssi;
    std::unique_ptr<Node> node;
    Pose2 start;
    bool killed = false;
    bool paused = false;
  };
  TeamOptions options_;
  planning::LoadedMap map_;
  std::unique_ptr<planning::FreeSpace> free_;
  std::unique_ptr<planning::TravelTable> travel_;
  hal::fake::SignalWorld signal_;
  mutable hal::fake::NormalSource noise_;
  hal::VirtualClock clock_;
  hal::ThreadCpuClock timer_;  // times the tasks (their cost, not preemption)
  Links links_{this};
  std::unique_ptr<hal::fake::RadioMedium> medium_;
  std::vector<std::unique_ptr<Robot>> robots_;
  bool blackout_ = false;
  std::vector<bool> out_of_range_;
};

}  // namespace commap::firmware::testing
