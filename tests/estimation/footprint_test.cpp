// The CommMap's size is what estimation/README.md ("Fixed memory") and comm_map.hpp say, so a
// change that grows it also changes what they state.
#include <gtest/gtest.h>

#include <cstddef>

#include "estimation/comm_map.hpp"

namespace commap::estimation {
namespace {

TEST(CommMapFootprint, IsWhatTheReadmeSays) {
  // 23.9 MB (23,865,840 bytes when written down), within 0.1 MB.
  EXPECT_GE(sizeof(CommMap), std::size_t{23'800'000});
  EXPECT_LT(sizeof(CommMap), std::size_t{24'000'000});
}

}  // namespace
}  // namespace commap::estimation
