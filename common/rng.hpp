// The project's one seeded random generator: splitmix64, specified bit for bit (unlike the
// standard distributions), so that the environments, the simulated signal and radio, the
// simulator's test pairs, commap-world's draws, the Kobuki emulator's faults and the GP's
// k-means++ seeding give the same numbers on every machine and standard library.
#pragma once

#include <cstdint>

namespace commap {

// splitmix64's output function: a strong 64-bit mix, also usable as a hash finaliser.
constexpr std::uint64_t splitmix64_mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

class SplitMix64 {
 public:
  constexpr explicit SplitMix64(std::uint64_t seed = 0) : state_(seed) {}
  constexpr std::uint64_t next() { return splitmix64_mix(state_ += 0x9e3779b97f4a7c15ULL); }
  // Uniform in [0, 1): the top 53 bits.
  constexpr double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Uniform in (0, 1): the top 53 bits shifted by half a step, so 0 and 1 never come out (for
  // log() in Box-Muller).
  constexpr double uniform_open() { return (static_cast<double>(next() >> 11) + 0.5) * 0x1.0p-53; }
  // Uniform in [a, b): uniform() scaled, the same arithmetic everywhere (std's distributions
  // are not specified bit for bit, so libstdc++ and libc++ draw different numbers). Two
  // statements: clang fuses a + s * u written as one expression into a multiply-add
  // (-ffp-contract=on; its constant folder then rounds once), g++ does not.
  constexpr double uniform(double a, double b) {
    const double scaled = (b - a) * uniform();
    return a + scaled;
  }
  // Uniform integer in [0, n), exactly (no modulo bias): draws below 2^64 mod n are rejected,
  // fewer than one in 2^63 / n. n == 0 gives 0.
  constexpr std::uint64_t below(std::uint64_t n) {
    if (n == 0) return 0;
    const std::uint64_t reject_below = (0 - n) % n;  // 2^64 mod n
    for (;;) {
      const std::uint64_t r = next();
      if (r >= reject_below) return r % n;
    }
  }
  constexpr std::uint64_t state() const { return state_; }

 private:
  std::uint64_t state_;
};

}  // namespace commap
