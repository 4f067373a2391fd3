// A harder simulated signal than the seed's, to test and tune the communication map against
// (issue 10): the RADAR path loss of SignalParams, but
//  (a) every connected piece of wall (8-connected occupied cells of the true world) has its own
//      loss, drawn once from a lognormal distribution;
//  (b) spatially correlated log-normal shadowing over the pair (a, b), symmetric in a and b: a
//      Gaussian field in dB with a squared-exponential kernel over the 4-D pair space, drawn as
//      random Fourier features (O(features) per evaluation);
//  (c) optionally, obstacles missing from the map: blobs added to the true world only, which
//      attenuate like walls but are not in the grid the robots and the map are given;
//  (d) reading noise of 2 dB (SignalParams::noise_sigma_db).
// Deterministic from RealisticParams::seed. Built once (it allocates: a copy of the grid, a label
// per cell, the features); every evaluation afterwards is const and allocation-free.
#pragma once

#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "common/result.hpp"
#include "hal/fake/true_signal.hpp"
#include "planning/occupancy_grid.hpp"
#include "planning/wall_pieces.hpp"

namespace commap::hal::fake {

struct RealisticParams {
  // Path loss, cutoff, clamp, noise and transmit offsets. wall_factor_db is used only for cells
  // outside the map (which read as occupied); max_walls still caps the crossings that attenuate
  // (the first max_walls along the segment, walked in the symmetric order of wall_count.hpp).
  SignalParams base = realistic_base_params();
  // (a) Loss of each wall piece (dB): exp(N(ln median, log_sd^2)). The defaults, median 5 dB and
  // log sd 0.45, give a mean of 5.53 dB, an sd of 2.62 dB and a 5-95 % range of 2.4-10.5 dB
  // ("a few dB to about ten": drywall to concrete).
  double wall_loss_median_db = 5.0;
  double wall_loss_log_sd = 0.45;
  // (b) Shadowing: marginal sd (dB) and the lengthscale l of the kernel (metres). For pairs whose
  // ends are far apart (|a - b| >> l) the correlation of pairs (a, b) and (a', b') is
  // exp(-(|a - a'|^2 + |b - b'|^2) / (2 l^2)): moving one end by l leaves e^-1/2 = 0.61.
  double shadow_sd_db = 4.0;
  double shadow_length_m = 3.0;
  int shadow_features = 256;  // random Fourier features (cost and smoothness of the draw)
  // (c) Obstacles missing from the map: discs of this radius centred in free space at least
  // radius + one cell from any obstacle (so each is its own wall piece); 0 = none.
  int missing_obstacles = 0;
  double missing_radius_m = 0.5;
  std::uint64_t seed = 1;  // walls' losses, shadowing features and missing obstacles

  // The paper's parameters with the reading noise of (d): 2 dB.
  static SignalParams realistic_base_params() {
    SignalParams p;
    p.noise_sigma_db = 2.0;
    return p;
  }
};

// Keys that refine the realistic preset (on top of the SignalParams keys of signal_params.hpp).
inline constexpr const char* kRealisticKeys =
    "wall_loss_median_db, wall_loss_log_sd, shadow_sd_db, shadow_length_m, shadow_features, missing_obstacles, "
    "missing_radius_m, realistic_seed";
// Applies one realistic key (value a plain decimal number) to p. Returns false in *known for a
// key that is not one of kRealisticKeys (p untouched, no error); an Error for a bad value,
// naming `source`.
Status apply_realistic_setting(std::string_view key, std::string_view value, std::string_view source,
                               RealisticParams& p, bool* known);

class RealisticSignal final : public TrueSignal {
 public:
  // Copies `map` (the grid the robots are given) and adds the missing obstacles to the copy.
  RealisticSignal(const planning::OccupancyGrid& map, const RealisticParams& params);

  const SignalParams& params() const override { return params_.base; }
  const RealisticParams& realistic() const { return params_; }
  double mean_dbm(Vec2 tx, Vec2 rx, int tx_robot = -1) const override;

  // The parts of mean_dbm, for tests and plots.
  // Path loss alone (dBm), as the seed's model with no walls.
  double path_loss_dbm(Vec2 a, Vec2 b) const;
  // Total wall loss (dB, >= 0) of the segment on the true world. Symmetric.
  double wall_loss_db(Vec2 a, Vec2 b) const;
  // Shadowing (dB): the Gaussian field, symmetric, marginal sd shadow_sd_db.
  double shadowing_db(Vec2 a, Vec2 b) const;
  // The correlation the kernel gives between the shadowing of two pairs (what shadowing_db
  // approaches as the features grow).
  double shadowing_correlation(Vec2 a, Vec2 b, Vec2 a2, Vec2 b2) const;

  // The true world: the map plus the missing obstacles.
  const planning::OccupancyGrid& truth_grid() const { return truth_; }
  // The wall pieces: 8-connected components of the truth grid's occupied cells, and their
  // losses (dB). component_of is -1 for a cell that is not occupied (or outside the map).
  int component_count() const { return static_cast<int>(losses_.size()); }
  int component_of(planning::CellIndex c) const;
  double component_loss_db(int component) const { return losses_[static_cast<std::size_t>(component)]; }
  // Centres of the missing obstacles (map frame).
  const std::vector<Vec2>& missing_centres() const { return missing_; }

 private:
  struct Feature {
    double wa_x, wa_y, wb_x, wb_y, phase;
  };
  double field(Vec2 a, Vec2 b) const;  // one unsymmetrised RFF draw with unit variance

  RealisticParams params_;
  planning::OccupancyGrid truth_;
  planning::WallPieces pieces_;      // the wall pieces of truth_ (planning/wall_pieces.hpp)
  std::vector<double> losses_;       // per component
  std::vector<Feature> features_;
  std::vector<Vec2> missing_;
  double feature_scale_ = 0.0;  // sqrt(2 / F)
};

// Choosing a true signal by preset name, for a configuration that names one (as the seed's
// signal_params_preset does for SignalParams): "paper" (= "50m"), "20m" or "realistic".
inline constexpr const char* kTrueSignalPresetNames = "paper (= 50m), 20m, realistic";
bool is_true_signal_preset(std::string_view name);
// The seed's model with that preset's parameters, or the realistic signal with its defaults and
// `seed`; nullptr for another name. The seed's model keeps a reference to `grid` (it must
// outlive the result), the realistic one a copy.
std::unique_ptr<TrueSignal> make_true_signal(std::string_view name, const planning::OccupancyGrid& grid,
                                             std::uint64_t seed = 1);

}  // namespace commap::hal::fake
