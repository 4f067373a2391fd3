// common/rng.hpp's draws are specified bit for bit: fixed expected values here, which any
// standard library and compiler must reproduce (the std distributions would not).
#include <gtest/gtest.h>

#include <array>
#include <cstdint>

#include "common/rng.hpp"

namespace commap {
namespace {

TEST(Rng, SplitMix64MatchesTheReferenceSequence) {
  // Vigna's splitmix64.c from state 0: the first output is 0xe220a8397b1dcdaf.
  SplitMix64 zero(0);
  EXPECT_EQ(zero.next(), 0xe220a8397b1dcdafULL);
  SplitMix64 r(1);
  EXPECT_EQ(r.next(), 10451216379200822465ULL);
  EXPECT_EQ(r.next(), 13757245211066428519ULL);
  EXPECT_EQ(r.next(), 17911839290282890590ULL);
}

TEST(Rng, UniformInARangeIsReproducible) {
  SplitMix64 r(7);
  EXPECT_DOUBLE_EQ(r.uniform(-2.0, 3.0), -0.050851258043642655);
  EXPECT_DOUBLE_EQ(r.uniform(-2.0, 3.0), -1.9160585273592194);
  EXPECT_DOUBLE_EQ(r.uniform(-2.0, 3.0), 2.503803403034417);
  SplitMix64 s(3);
  for (int i = 0; i < 10000; ++i) {
    const double u = s.uniform(5.0, 6.0);
    ASSERT_GE(u, 5.0);
    ASSERT_LT(u, 6.0);
  }
}

TEST(Rng, BelowIsReproducibleAndInRange) {
  SplitMix64 r(9);
  const std::array<std::uint64_t, 6> want = {4, 4, 0, 0, 5, 0};
  for (const std::uint64_t w : want) EXPECT_EQ(r.below(6), w);
  // n == 1 always gives 0 (and still draws); n == 0 gives 0 without drawing.
  SplitMix64 one(11);
  EXPECT_EQ(one.below(1), 0u);
  EXPECT_EQ(one.state(), 11400714819323198496ULL);
  SplitMix64 none(11);
  EXPECT_EQ(none.below(0), 0u);
  EXPECT_EQ(none.state(), 11u);
  // Just above 2^63 almost half the draws are rejected (no modulo bias); the values replay.
  SplitMix64 big(5);
  const std::uint64_t n = (1ULL << 63) + 1;
  EXPECT_EQ(big.below(n), 4654242949169100535ULL);
  EXPECT_EQ(big.below(n), 8957066056171264800ULL);
  EXPECT_EQ(big.below(n), 204786321411665706ULL);
}

TEST(Rng, BelowIsUniform) {
  // 60000 draws over 6 values: each count within 5 standard deviations of 10000.
  SplitMix64 r(2026);
  std::array<int, 6> count{};
  for (int i = 0; i < 60000; ++i) ++count[static_cast<std::size_t>(r.below(6))];
  for (const int c : count) EXPECT_NEAR(c, 10000, 5 * 91.3);
}

}  // namespace
}  // namespace commap
