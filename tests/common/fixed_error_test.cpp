// Tests of common/fixed_error.hpp: printf-style messages in a fixed buffer, cut at its capacity,
// set without touching the heap, and made an Error where allocation is allowed.
#include <gtest/gtest.h>

#include <string>

#include "common/fixed_error.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap {
namespace {

TEST(FixedError, StartsEmptyAndTakesAFormattedMessage) {
  FixedError e;
  EXPECT_TRUE(e.empty());
  EXPECT_EQ(e.view(), "");
  e.set("followers: at most %zu, got %d", std::size_t{5}, 6);
  EXPECT_FALSE(e.empty());
  EXPECT_EQ(e.view(), "followers: at most 5, got 6");
  EXPECT_STREQ(e.c_str(), "followers: at most 5, got 6");
  e.set("%s", "second");  // replaces, does not append
  EXPECT_EQ(e.view(), "second");
  e.clear();
  EXPECT_TRUE(e.empty());
}

TEST(FixedError, ALongMessageIsCutAtTheCapacity) {
  FixedError e;
  const std::string long_text(300, 'x');
  e.set("%s", long_text.c_str());
  EXPECT_EQ(e.view(), long_text.substr(0, FixedError::kCapacity - 1));
}

TEST(FixedError, SettingDoesNotAllocateAndToErrorKeepsTheMessage) {
  FixedError e;
  {
    test::HeapTripwire wire(test::HeapTripwire::Mode::kFail);
    e.set("distance[%zu][%zu]: must be finite and >= 0, got %g", std::size_t{1}, std::size_t{2}, -0.5);
    EXPECT_EQ(wire.violations(), 0u);
  }
  const Error err = e.to_error();
  EXPECT_EQ(err.message, "distance[1][2]: must be finite and >= 0, got -0.5");
}

}  // namespace
}  // namespace commap
