// JobSlot: one job at a time, fresh ids, results only once delivered and their time has come.
#include "firmware/mission/job_slot.hpp"

#include <gtest/gtest.h>

namespace commap::firmware {
namespace {

TEST(JobSlot, OneJobAtATimeHandedOverThroughItsStates) {
  std::uint64_t posted = 0;
  JobSlot slot(posted);
  EXPECT_TRUE(slot.idle());
  EXPECT_FALSE(slot.start());  // nothing posted
  ASSERT_TRUE(slot.post_path({0.0, 0.0}, {3.0, 4.0}));
  EXPECT_EQ(posted, 1u);
  EXPECT_TRUE(slot.waiting());
  EXPECT_EQ(slot.open(JobKind::kPlanPair), nullptr);  // busy
  EXPECT_FALSE(slot.post_path({0.0, 0.0}, {1.0, 1.0}));
  const std::uint32_t id = slot.job().id;
  ASSERT_TRUE(slot.start());
  EXPECT_FALSE(slot.waiting());
  slot.finish({});
  EXPECT_FALSE(slot.take_ready(0));  // done, not yet delivered
  slot.deliver(1000);
  EXPECT_FALSE(slot.take_ready(999));  // its results reach the loop at 1000
  EXPECT_TRUE(slot.take_ready(1000));
  EXPECT_TRUE(slot.idle());
  EXPECT_TRUE(slot.is_path_to({3.0, 4.0}));
  EXPECT_FALSE(slot.is_path_to({3.0, 4.1}));
  Job* j = slot.open(JobKind::kPlanRegion);
  ASSERT_NE(j, nullptr);
  EXPECT_EQ(j->id, id + 1);
  EXPECT_FALSE(j->ok);
  EXPECT_FALSE(slot.is_path_to({3.0, 4.0}));  // a plan now
}

}  // namespace
}  // namespace commap::firmware
