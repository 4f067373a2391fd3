// The simulated WiFi signal of the seed paper: the RADAR wall-attenuation model (Bahl and
// Padmanabhan 2000) with per-reading Gaussian noise, the -93 dBm cutoff, clamping at -10 dBm and
// optional per-robot transmit offsets that make links asymmetric. Pure and allocation-free.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string_view>

#include "common/capacities.hpp"
#include "common/rng.hpp"
#include "common/vec2.hpp"
#include "planning/occupancy_grid.hpp"
#include "planning/wall_count.hpp"

namespace commap::hal::fake {

// Robots a parameter set can give a transmit offset to (robot ids 0..kMaxSignalRobots-1).
inline constexpr int kMaxSignalRobots = static_cast<int>(capacity::kSignalRobots);

struct SignalParams {
  // S(d) = p_d0 - 10 path_loss log10(max(d, d0) / d0) - wall_factor min(max_walls, walls)
  double p_d0_dbm = -38.0;       // signal at the reference distance
  double d0_m = 1.0;             // reference distance; closer than this reads as at d0
  double path_loss = 2.3;        // path-loss exponent
  double wall_factor_db = 3.37;  // attenuation per wall crossed
  int max_walls = 5;             // walls beyond this many attenuate no more
  double cutoff_dbm = -93.0;     // weakest signal a radio reports; a link needs it both ways
  double max_dbm = -10.0;        // readings are clamped to at most this
  // R_c, the indicative communication range: not part of S(d) (a link is decided by the cutoff
  // alone) but the distance within which pairs are drawn when sampling readings or candidate
  // pairs, and from which the seed's backup rules derive (R_c / 3, R_c / 2 with sight).
  double range_m = 50.0;
  double noise_sigma_db = 1.0;   // standard deviation of the Gaussian noise of each reading
  // Transmit-power offset of each robot (dB, added to what its peers receive from it).
  std::array<double, kMaxSignalRobots> tx_offset_db{};

  double tx_offset(int robot) const {
    return robot >= 0 && robot < kMaxSignalRobots ? tx_offset_db[static_cast<std::size_t>(robot)] : 0.0;
  }
};

// The seed paper's parameters (the defaults of SignalParams): 50 m range.
SignalParams paper_signal_params();
// The seed authors' second set, for a 20 m range: path loss 4.1, 2 dB per wall.
SignalParams range20_signal_params();
// "paper" (also "50m") or "20m"; nullopt for any other name.
std::optional<SignalParams> signal_params_preset(std::string_view name);
inline constexpr const char* kSignalPresetNames = "paper (= 50m), 20m";

// The mean signal (dBm) over distance d (metres) and `walls` walls, before offsets, noise and
// clamping.
double mean_signal_dbm(const SignalParams& p, double distance_m, int walls);

// The mean signal received from robot `tx_robot` (-1: no offset).
inline double mean_received_dbm(const SignalParams& p, double distance_m, int walls, int tx_robot) {
  return mean_signal_dbm(p, distance_m, walls) + p.tx_offset(tx_robot);
}

// A link exists when each robot receives the other's mean signal at or above the cutoff.
bool link_exists(const SignalParams& p, double distance_m, int walls, int robot_a, int robot_b);

// One reading from a mean signal: adds noise, clamps at max_dbm; nullopt when the noisy value is
// below the cutoff (the radio reports nothing then).
std::optional<double> noisy_reading(const SignalParams& p, double mean_dbm, double standard_normal);

// A standard normal variate from a 64-bit generator (Box-Muller on 53-bit uniforms), so that
// runs are identical with every standard library (std::normal_distribution is not specified).
class NormalSource {
 public:
  explicit NormalSource(std::uint64_t seed) : rng_(seed) {}
  double next();

 private:
  SplitMix64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// Draws each robot's transmit offset from N(0, sigma^2) with the given seed (replacing all).
void draw_tx_offsets(SignalParams& p, double sigma_db, std::uint64_t seed);

// The model over a map: walls are counted on the grid (wall_count.hpp; the FCL view agrees).
// Holds a reference to the grid, which must outlive it.
class SignalWorld {
 public:
  SignalWorld(const planning::OccupancyGrid& grid, const SignalParams& params) : grid_(&grid), params_(params) {}
  const SignalParams& params() const { return params_; }
  const planning::OccupancyGrid& grid() const { return *grid_; }

  int walls(Vec2 a, Vec2 b) const { return grid_wall_count(*grid_, a, b); }
  // Mean signal (dBm) that a receiver at rx gets from robot tx_robot (-1: none) at tx.
  double mean_dbm(Vec2 tx, Vec2 rx, int tx_robot = -1) const {
    return mean_received_dbm(params_, distance(tx, rx), walls(tx, rx), tx_robot);
  }
  bool link(Vec2 a, Vec2 b, int robot_a = -1, int robot_b = -1) const {
    return link_exists(params_, distance(a, b), walls(a, b), robot_a, robot_b);
  }
  // One noisy reading at rx of robot tx_robot's signal from tx; nullopt below the cutoff.
  std::optional<double> reading(Vec2 tx, Vec2 rx, int tx_robot, NormalSource& noise) const {
    return noisy_reading(params_, mean_dbm(tx, rx, tx_robot), noise.next());
  }

 private:
  const planning::OccupancyGrid* grid_;
  SignalParams params_;
};

}  // namespace commap::hal::fake
