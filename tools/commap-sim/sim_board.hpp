// commap-sim's boards: each robot's simulated hardware (a Kobuki emulator behind an in-memory
// serial pipe, driven by the real hal/kobuki driver; optionally an external pose source that
// reports the true pose plus noise), and the fleet that joins them through one radio medium
// whose link model is the world's signal at the robots' true poses. All sized at construction;
// stepping, the links and the pose source never allocate.
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "common/capacities.hpp"
#include "common/pose.hpp"
#include "hal/fake/fake_rssi.hpp"
#include "hal/fake/kobuki_emulator.hpp"
#include "hal/fake/kobuki_emulator_pipe.hpp"
#include "hal/fake/link_model.hpp"
#include "hal/fake/radio_medium.hpp"
#include "hal/fake/signal_model.hpp"
#include "hal/fake/true_signal.hpp"
#include "hal/fake/virtual_clock.hpp"
#include "hal/kobuki/kobuki_base.hpp"
#include "hal/pose_source.hpp"

namespace commap::sim {

// `local` (a pose in a frame whose origin is `origin` in the map frame) in the map frame.
Pose2 compose(const Pose2& origin, const Pose2& local);

// The true pose plus Gaussian noise: x and y with sigma_m each, yaw with sigma_m / 1 m radians
// (0.1 m gives 0.1 rad). Its covariance says so; its stamp is the clock's now.
class NoisyPoseSource final : public hal::PoseSource {
 public:
  using TruthFn = Pose2 (*)(const void* ctx);
  NoisyPoseSource(TruthFn truth, const void* ctx, double sigma_m, std::uint64_t seed)
      : truth_(truth), ctx_(ctx), sigma_(sigma_m), noise_(seed) {}
  std::optional<PoseEstimate> pose(hal::Nanos now) override;

 private:
  TruthFn truth_;
  const void* ctx_;
  double sigma_;
  hal::fake::NormalSource noise_;
};

// One robot's board, without its radio (the fleet's medium owns those).
class SimBoard {
 public:
  // `start`: where the robot stands in the map frame; the emulator's own frame starts there.
  SimBoard(int id, const Pose2& start, double pose_noise_m, std::uint64_t seed);
  SimBoard(const SimBoard&) = delete;
  SimBoard& operator=(const SimBoard&) = delete;

  int id() const { return id_; }
  void step(hal::Nanos dt) { emulator_.step(dt); }
  Pose2 true_pose() const { return compose(start_, emulator_.true_pose()); }
  const Pose2& start() const { return start_; }
  hal::MotorBase& base() { return base_; }
  const hal::kobuki::KobukiBase& kobuki() const { return base_; }
  hal::fake::KobukiEmulator& emulator() { return emulator_; }
  // The external pose source, or null (dead reckoning) without pose noise.
  hal::PoseSource* pose_source() { return pose_ ? &*pose_ : nullptr; }

 private:
  int id_;
  Pose2 start_;
  hal::fake::KobukiEmulator emulator_;
  hal::fake::KobukiEmulatorPipe pipe_;
  hal::kobuki::KobukiBase base_;
  std::optional<NoisyPoseSource> pose_;
};

// The signal between the robots' true poses: a datagram from robot `from` reaches `to` with a
// noisy reading of the world's signal (with `from`'s transmit offset) when above the cutoff.
// The mean signal of each ordered pair is kept with the two positions it was computed at: every
// datagram asks for it, and while both robots stand (polling, waiting for a partner) their
// positions repeat exactly, so the walk through the walls and the shadowing's features are
// skipped. The noise is drawn for every datagram as before, so results do not change.
class SimLinks final : public hal::LinkModel {
 public:
  SimLinks(const hal::fake::TrueSignal& world, const std::vector<std::unique_ptr<SimBoard>>& boards,
           std::uint64_t seed)
      : world_(world), boards_(boards), noise_(seed) {}
  std::optional<double> signal_dbm(int from, int to) const override;

 private:
  const hal::fake::TrueSignal& world_;
  const std::vector<std::unique_ptr<SimBoard>>& boards_;
  mutable hal::fake::NormalSource noise_;  // one stream, drawn in the medium's (deterministic) order
  struct LastMean {
    Vec2 tx{NAN, NAN}, rx{NAN, NAN};  // NaN never compares equal: empty until the first datagram
    double mean_dbm = 0.0;
  };
  mutable LastMean last_[capacity::kMaxTeam][capacity::kMaxTeam];
};

struct FleetSettings {
  std::vector<Pose2> starts;  // one per robot; robot ids are 0..N-1
  double pose_noise_m = 0.0;
  double loss = 0.0;
  std::uint64_t seed = 1;
};

// N boards on one virtual clock, one radio medium and one fake RSSI source each.
class SimFleet {
 public:
  SimFleet(const hal::fake::TrueSignal& world, const FleetSettings& s);
  SimFleet(const SimFleet&) = delete;
  SimFleet& operator=(const SimFleet&) = delete;

  int robots() const { return static_cast<int>(boards_.size()); }
  hal::VirtualClock& clock() { return clock_; }
  SimBoard& board(int i) { return *boards_[static_cast<std::size_t>(i)]; }
  const SimBoard& board(int i) const { return *boards_[static_cast<std::size_t>(i)]; }
  hal::Radio& radio(int i) { return medium_->radio(i); }
  hal::RssiSource& rssi(int i) { return *rssi_[static_cast<std::size_t>(i)]; }
  const hal::fake::RadioMedium& medium() const { return *medium_; }
  // Advances the clock by dt and steps every emulator by dt (robot order).
  void step(hal::Nanos dt);

 private:
  hal::VirtualClock clock_;
  std::vector<std::unique_ptr<SimBoard>> boards_;
  SimLinks links_;
  std::unique_ptr<hal::fake::RadioMedium> medium_;
  std::vector<std::unique_ptr<hal::fake::FakeRssiSource>> rssi_;
};

}  // namespace commap::sim
