// The RADAR wall-attenuation model with noise, cutoff and transmit offsets (see signal_model.hpp).
#include "hal/fake/signal_model.hpp"

#include <algorithm>
#include <numbers>

namespace commap::hal::fake {

SignalParams paper_signal_params() { return SignalParams{}; }

SignalParams range20_signal_params() {
  SignalParams p;
  p.path_loss = 4.1;
  p.wall_factor_db = 2.0;
  p.range_m = 20.0;
  return p;
}

std::optional<SignalParams> signal_params_preset(std::string_view name) {
  if (name == "paper" || name == "50m") return paper_signal_params();
  if (name == "20m") return range20_signal_params();
  return std::nullopt;
}

double mean_signal_dbm(const SignalParams& p, double distance_m, int walls) {
  const double d = std::max(distance_m, p.d0_m);
  const int w = std::clamp(walls, 0, std::max(0, p.max_walls));
  return p.p_d0_dbm - 10.0 * p.path_loss * std::log10(d / p.d0_m) - p.wall_factor_db * w;
}

bool link_exists(const SignalParams& p, double distance_m, int walls, int robot_a, int robot_b) {
  const double s = mean_signal_dbm(p, distance_m, walls);
  return s + p.tx_offset(robot_a) >= p.cutoff_dbm && s + p.tx_offset(robot_b) >= p.cutoff_dbm;
}

std::optional<double> noisy_reading(const SignalParams& p, double mean_dbm, double standard_normal) {
  const double v = mean_dbm + p.noise_sigma_db * standard_normal;
  if (!(v >= p.cutoff_dbm)) return std::nullopt;  // also NaN
  return std::min(v, p.max_dbm);
}

double NormalSource::next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double r = std::sqrt(-2.0 * std::log(rng_.uniform_open()));
  const double theta = 2.0 * std::numbers::pi * rng_.uniform_open();
  spare_ = r * std::sin(theta);
  has_spare_ = true;
  return r * std::cos(theta);
}

void draw_tx_offsets(SignalParams& p, double sigma_db, std::uint64_t seed) {
  NormalSource n(seed);
  for (double& o : p.tx_offset_db) o = sigma_db * n.next();
}

}  // namespace commap::hal::fake
