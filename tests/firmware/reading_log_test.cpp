// The reading log: each reading once, the per-taker summary, readings from a sequence on.
#include "firmware/readings/reading_log.hpp"

#include <gtest/gtest.h>

#include <array>
#include <vector>

namespace commap::firmware {
namespace {

estimation::Reading reading(std::uint16_t robot, std::uint32_t seq) {
  estimation::Reading r;
  r.pair.src = {1.0 * seq, 2.0};
  r.pair.dst = {3.0, 4.0 + robot};
  r.rssi_dbm = -50.0 - seq % 30;
  r.robot = robot;
  r.seq = seq;
  return r;
}

TEST(ReadingLog, KeepsEachReadingOnceAndSummarisesThePrefix) {
  const std::array<int, 3> team{0, 3, 5};
  ReadingLog log(team);
  EXPECT_EQ(log.add(reading(3, 0)), ReadingLog::AddResult::kAdded);
  EXPECT_EQ(log.add(reading(3, 1)), ReadingLog::AddResult::kAdded);
  EXPECT_EQ(log.add(reading(3, 1)), ReadingLog::AddResult::kDuplicate);
  EXPECT_EQ(log.held_below(3), 2u);
  // A gap: 3 arrives before 2.
  EXPECT_EQ(log.add(reading(3, 3)), ReadingLog::AddResult::kAdded);
  EXPECT_EQ(log.held_below(3), 2u);
  EXPECT_EQ(log.add(reading(3, 2)), ReadingLog::AddResult::kAdded);
  EXPECT_EQ(log.held_below(3), 4u);
  EXPECT_EQ(log.size(), 4u);
  EXPECT_EQ(log.count_of(3), 4u);
  EXPECT_EQ(log.held_below(0), 0u);
}

TEST(ReadingLog, RefusesTakersOutsideTheTeam) {
  const std::array<int, 2> team{0, 1};
  ReadingLog log(team);
  EXPECT_EQ(log.add(reading(2, 0)), ReadingLog::AddResult::kInvalid);
  EXPECT_EQ(log.add(reading(70, 0)), ReadingLog::AddResult::kInvalid);
  EXPECT_EQ(log.size(), 0u);
}

TEST(ReadingLog, ReadingsOfATakerFromASequenceInOrder) {
  const std::array<int, 2> team{0, 1};
  ReadingLog log(team);
  for (std::uint32_t s : {5u, 1u, 0u, 3u, 2u, 4u, 9u}) ASSERT_EQ(log.add(reading(1, s)), ReadingLog::AddResult::kAdded);
  (void)log.add(reading(0, 0));
  std::array<estimation::Reading, 4> out{};
  std::size_t n = log.readings_of(1, 2, out);
  ASSERT_EQ(n, 4u);
  EXPECT_EQ(out[0].seq, 2u);
  EXPECT_EQ(out[1].seq, 3u);
  EXPECT_EQ(out[2].seq, 4u);
  EXPECT_EQ(out[3].seq, 5u);
  n = log.readings_of(1, 6, out);
  ASSERT_EQ(n, 1u);
  EXPECT_EQ(out[0].seq, 9u);
  EXPECT_EQ(log.readings_of(1, 10, out), 0u);
  std::array<int, 8> takers{};
  ASSERT_EQ(log.takers(takers), 2u);
  EXPECT_EQ(takers[0], 0);
  EXPECT_EQ(takers[1], 1);
  EXPECT_EQ(log.held_below(1), 6u);
}

}  // namespace
}  // namespace commap::firmware
