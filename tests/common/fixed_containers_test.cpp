// Tests of the fixed-capacity containers in common/ and of the heap tripwire itself.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "common/fixed_vector.hpp"
#include "common/ring_buffer.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap {
namespace {

// Keeps the optimiser from eliding an allocation whose result is otherwise unused.
void escape(const void* p) { asm volatile("" : : "g"(p) : "memory"); }

TEST(FixedVector, RefusesWhenFullAndCountsOverflow) {
  FixedVector<int, 3> v;
  EXPECT_TRUE(v.push_back(1));
  EXPECT_TRUE(v.push_back(2));
  EXPECT_TRUE(v.push_back(3));
  EXPECT_TRUE(v.full());
  EXPECT_FALSE(v.push_back(4));
  EXPECT_EQ(v.emplace_back(5), nullptr);
  EXPECT_EQ(v.size(), 3u);
  EXPECT_EQ(v.overflows(), 2u);
  EXPECT_EQ(v[2], 3);
}

TEST(FixedVector, SwapRemoveAndTruncateDestroyElements) {
  auto counter = std::make_shared<int>(0);
  {
    FixedVector<std::shared_ptr<int>, 4> v;
    for (int i = 0; i < 4; ++i) ASSERT_TRUE(v.push_back(counter));
    EXPECT_EQ(counter.use_count(), 5);
    v.swap_remove(0);
    EXPECT_EQ(counter.use_count(), 4);
    v.truncate(1);
    EXPECT_EQ(counter.use_count(), 2);
  }
  EXPECT_EQ(counter.use_count(), 1);
}

TEST(FixedVector, CopyKeepsElements) {
  FixedVector<std::string, 2> a;
  ASSERT_TRUE(a.push_back("x"));
  FixedVector<std::string, 2> b = a;
  ASSERT_TRUE(b.push_back("y"));
  EXPECT_EQ(a.size(), 1u);
  EXPECT_EQ(b[0], "x");
  EXPECT_EQ(b[1], "y");
}

TEST(FixedVector, NeverAllocates) {
  FixedVector<double, 1000> v;
  test::HeapTripwire wire(test::HeapTripwire::Mode::kFail);
  for (int i = 0; i < 2000; ++i) (void)v.push_back(i);
  EXPECT_EQ(wire.violations(), 0u);
  EXPECT_EQ(v.overflows(), 1000u);
}

TEST(RingBuffer, RefuseNewPolicy) {
  RingBuffer<int, 3> r;
  EXPECT_TRUE(r.push(1));
  EXPECT_TRUE(r.push(2));
  EXPECT_TRUE(r.push(3));
  EXPECT_FALSE(r.push(4));
  EXPECT_EQ(r.overflows(), 1u);
  EXPECT_EQ(r.pop().value(), 1);
  EXPECT_TRUE(r.push(5));
  EXPECT_EQ(r[0], 2);
  EXPECT_EQ(r[2], 5);
}

TEST(RingBuffer, DropOldestPolicyKeepsNewest) {
  RingBuffer<int, 3, WhenFull::kDropOldest> r;
  for (int i = 1; i <= 5; ++i) EXPECT_TRUE(r.push(i));
  EXPECT_EQ(r.overflows(), 2u);
  EXPECT_EQ(r.size(), 3u);
  EXPECT_EQ(r.pop().value(), 3);
  EXPECT_EQ(r.pop().value(), 4);
  EXPECT_EQ(r.pop().value(), 5);
  EXPECT_FALSE(r.pop().has_value());
}

TEST(RingBuffer, DropFrontWraps) {
  RingBuffer<int, 4> r;
  for (int round = 0; round < 10; ++round) {
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(r.push(round * 10 + i));
    r.drop_front(2);
    ASSERT_EQ(r.pop().value(), round * 10 + 2);
  }
  EXPECT_TRUE(r.empty());
}

TEST(HeapTripwire, CountsAllocationsOnlyWhileArmed) {
  std::vector<int> before(10);
  test::HeapTripwire wire;
  EXPECT_EQ(wire.violations(), 0u);
  auto p = std::make_unique<int>(3);
  std::vector<int> v(100);
  escape(p.get());
  escape(v.data());
  EXPECT_EQ(wire.violations(), 2u);
}

TEST(HeapTripwire, FailModeThrowsBadAlloc) {
  test::HeapTripwire wire(test::HeapTripwire::Mode::kFail);
  EXPECT_THROW({ std::vector<int> v(10); escape(v.data()); }, std::bad_alloc);
  EXPECT_EQ(wire.violations(), 1u);
}

TEST(HeapTripwire, NestedScopesRestoreState) {
  {
    test::HeapTripwire outer;
    {
      test::HeapTripwire inner(test::HeapTripwire::Mode::kFail);
    }
    // Back in the outer (counting) scope: allocation is counted, not failed.
    auto p = std::make_unique<int>(1);
    escape(p.get());
    EXPECT_EQ(outer.violations(), 1u);
  }
  // Disarmed: no throw.
  auto q = std::make_unique<int>(2);
  EXPECT_EQ(*q, 2);
}

}  // namespace
}  // namespace commap
