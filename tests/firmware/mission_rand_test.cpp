// RandWalk on the mission bench: one random destination in the free space after another, each
// path asked for once and driven.
#include "firmware/mission/rand_walk.hpp"

#include <gtest/gtest.h>

#include "tests/firmware/mission_bench.hpp"

namespace commap::firmware {
namespace {

using testing::MissionBench;

TEST(RandWalk, DrivesToOneRandomFreeDestinationAfterAnother) {
  MissionBench b{Strategy::kRand, 1};
  RandWalk m{b.services(0)};
  m.enter(b.clock.now());
  Vec2 previous{-1.0, -1.0};
  for (int k = 0; k < 3; ++k) {
    b.advance_s(0.1);
    m.run(b.clock.now());
    ASSERT_EQ(b.jobs.job().kind, JobKind::kPath);
    const Vec2 to = m.destination();
    EXPECT_TRUE(b.free_space.is_free(to));
    EXPECT_GT(distance(to, previous), 1e-6);
    EXPECT_EQ(b.counters.destinations, static_cast<std::uint64_t>(k + 1));
    EXPECT_EQ(b.counters.plans, 0u);
    b.advance_s(0.1);
    m.run(b.clock.now());  // the job is not done: nothing new is asked
    EXPECT_EQ(b.counters.jobs, static_cast<std::uint64_t>(k + 1));
    ASSERT_TRUE(b.finish_job([](Job& j) {
      j.ok = true;
      j.path = MissionBench::path(j.from, j.to);
    }));
    b.advance_s(0.1);
    m.run(b.clock.now());
    ASSERT_TRUE(b.drive.active());
    EXPECT_EQ(m.mode(), Mode::kDriving);
    b.arrive();
    previous = to;
  }
}

}  // namespace
}  // namespace commap::firmware
