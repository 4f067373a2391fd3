// The communication map's data: a location pair (source, receiver, and the walls between them
// as counted by the caller in the known map), a reading on it, and the model's settings.
#pragma once

#include <cstdint>

#include "common/vec2.hpp"

namespace commap::estimation {

// x = (p_src, p_dst). `walls` is the number of walls the segment crosses in the known map; only
// the map-aware mean uses it. estimation/ never looks at a map itself: the caller (firmware,
// tools) counts walls with planning/ and passes them in.
struct LocationPair {
  Vec2 src;
  Vec2 dst;
  std::uint16_t walls = 0;
};

// One received-signal reading, identified across the team by (robot, seq). A censored reading
// is a poll that got no reply within its window: the signal on the pair was below rssi_dbm
// (the link's cutoff), not at it. Readings and censored readings share one id space.
struct Reading {
  LocationPair pair;
  double rssi_dbm = 0.0;
  std::uint16_t robot = 0;
  std::uint32_t seq = 0;
  bool censored = false;
};

inline std::uint64_t reading_key(std::uint16_t robot, std::uint32_t seq) {
  return (static_cast<std::uint64_t>(robot) << 32) | seq;
}

// Prior mean m(x), linear in its parameters beta:
//   constant:  beta0
//   pathloss:  beta0 - 10 beta1 log10(max(d, d0))
//   map:       beta0 - 10 beta1 log10(max(d, d0)) - beta2 min(walls, wall_cap)
enum class MeanKind : std::uint8_t { kConstant = 0, kPathLoss = 1, kMapAware = 2 };
// Isotropic: one lengthscale over the 4-D pair. Ard: one for the source coordinates and one
// for the destination coordinates. Reciprocal: the isotropic kernel averaged over both
// directions, k_r(x, x') = (k(x, x') + k(x, swap(x'))) / 2 with swap(a, b) = (b, a), so
// f(a, b) = f(b, a) a priori (radio links are reciprocal; per-robot transmit-power offsets do
// not depend on place and go to the noise). Every reading then informs both directions.
enum class KernelKind : std::uint8_t { kIsotropic = 0, kArd = 1, kReciprocal = 2 };
// Kernels with one lengthscale for source and destination (all but Ard).
constexpr bool shared_lengthscale(KernelKind k) { return k != KernelKind::kArd; }

inline int mean_feature_count(MeanKind k) {
  return k == MeanKind::kConstant ? 1 : (k == MeanKind::kPathLoss ? 2 : 3);
}
const char* to_string(MeanKind k);
const char* to_string(KernelKind k);

// 1e-6 of the unit prior variance: keeps K_uu positive definite when two inducing pairs nearly
// coincide (k-means can put centres within centimetres), and moves the bound by about that
// relative amount, far below what the fit resolves.
inline constexpr double kDefaultJitter = 1e-6;

struct ModelConfig {
  MeanKind mean = MeanKind::kMapAware;
  // Reciprocal by default: on the office comparison it matches the exact isotropic GP where the
  // isotropic sparse map at the same M is 9-14 % worse (estimation/README.md, "Kernels").
  KernelKind kernel = KernelKind::kReciprocal;
  int inducing = 128;           // M, 1..kMaxInducing
  double d0 = 1.0;              // path-loss reference distance, metres
  int wall_cap = 5;             // walls beyond this add no attenuation (RADAR model's C)
  double jitter = kDefaultJitter;  // added to the diagonal of the unit-variance K_uu
  double lengthscale_min = 0.5; // search range of the lengthscales, metres
  double lengthscale_max = 200.0;
  double noise_var_min = 1e-3;  // dB^2, keeps the bound finite on noiseless data
  // Fitting only (not stored in map files): Adam steps on the inducing pairs against the bound
  // after k-means and the lengthscale search; each costs two data passes of the budget.
  int inducing_steps = 8;
  // Not stored in map files: the local exact correction on top of the sparse map
  // (local_correction.hpp), rebuilt from the stored readings with every posterior.
  bool local_correction = true;
  // Not stored in map files: per-wall-piece offsets (wall_offsets.hpp) when the map is given
  // the wall pieces of the known map (CommMap::set_wall_pieces).
  bool wall_offsets = true;
};

// The starting point of the first fit and the prior before it. Only the lengthscale matters to
// a fit (it starts the outer search; s2, sn2 and beta are solved in closed form at every step);
// the rest is the prior a map predicts with before its first fit.
//  - 10 m: room scale, where indoor shadowing decorrelates; the search's first steps double it.
//  - s2 = 25 dB^2 (5 dB): typical indoor shadowing; sn2 = 4 dB^2 (2 dB): typical RSSI noise.
//  - beta: -60 dBm at d0, exponent 2 (free space), 3 dB a wall (RADAR's order of magnitude).
inline constexpr double kInitialLengthscale = 10.0;
inline constexpr double kInitialSignalVar = 25.0;
inline constexpr double kInitialNoiseVar = 4.0;
inline constexpr double kInitialBeta[3] = {-60.0, 2.0, 3.0};

struct Hyperparameters {
  double lengthscale[2] = {kInitialLengthscale, kInitialLengthscale};  // [source, destination]
  double signal_var = kInitialSignalVar;  // s2, dB^2
  double noise_var = kInitialNoiseVar;    // sn2, dB^2
  double beta[3] = {kInitialBeta[0], kInitialBeta[1], kInitialBeta[2]};  // mean parameters (unused entries ignored)
};

}  // namespace commap::estimation
