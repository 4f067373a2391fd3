// The true signal of a simulated world behind one small interface, so that a tool or the
// simulator can draw readings from either the seed's RADAR model (SignalWorld) or the harder
// "realistic" model (realistic_signal.hpp) without knowing which. Evaluation is const and
// allocation-free for both.
#pragma once

#include <optional>

#include "common/vec2.hpp"
#include "hal/fake/signal_model.hpp"

namespace commap::hal::fake {

class TrueSignal {
 public:
  virtual ~TrueSignal() = default;
  // Cutoff, clamp, noise and transmit offsets (the parts every model shares).
  virtual const SignalParams& params() const = 0;
  // Noiseless mean signal (dBm) that a receiver at rx gets from robot tx_robot (-1: no offset)
  // at tx: what a reading scatters around, before noise, cutoff and clamping.
  virtual double mean_dbm(Vec2 tx, Vec2 rx, int tx_robot = -1) const = 0;

  // A link exists when each end receives the other's mean signal at or above the cutoff.
  bool link(Vec2 a, Vec2 b, int robot_a = -1, int robot_b = -1) const {
    return mean_dbm(a, b, robot_a) >= params().cutoff_dbm && mean_dbm(b, a, robot_b) >= params().cutoff_dbm;
  }
  // One noisy reading at rx of robot tx_robot's signal from tx; nullopt below the cutoff.
  std::optional<double> reading(Vec2 tx, Vec2 rx, int tx_robot, NormalSource& noise) const {
    return noisy_reading(params(), mean_dbm(tx, rx, tx_robot), noise.next());
  }
};

// The seed's model (the default everywhere) as a TrueSignal: the same numbers as SignalWorld.
// Holds a reference to the grid, which must outlive it.
class SeedSignal final : public TrueSignal {
 public:
  SeedSignal(const planning::OccupancyGrid& grid, const SignalParams& params) : world_(grid, params) {}
  const SignalParams& params() const override { return world_.params(); }
  double mean_dbm(Vec2 tx, Vec2 rx, int tx_robot = -1) const override { return world_.mean_dbm(tx, rx, tx_robot); }
  const SignalWorld& world() const { return world_; }

 private:
  SignalWorld world_;
};

}  // namespace commap::hal::fake
