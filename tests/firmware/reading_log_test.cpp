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

estimation::Reading censored(std::uint16_t robot, std::uint32_t seq) {
  estimation::Reading r = reading(robot, seq);
  r.rssi_dbm = -93.0;
  r.censored = true;
  return r;
}

TEST(ReadingLog, CensoredReadingsShareTheSequenceTheSummaryAndRelay) {
  const std::array<int, 2> team{0, 1};
  ReadingLog log(team);
  // Robot 1's sequence: 0 read, 1 censored, 2 read, 3 censored (arriving out of order), 4 read.
  ASSERT_EQ(log.add(reading(1, 0), 10), ReadingLog::AddResult::kAdded);
  ASSERT_EQ(log.add(censored(1, 1), 11), ReadingLog::AddResult::kAdded);
  ASSERT_EQ(log.add(reading(1, 2), 12), ReadingLog::AddResult::kAdded);
  EXPECT_EQ(log.held_below(1), 3u);  // the censored one closes the gap
  ASSERT_EQ(log.add(reading(1, 4), 13), ReadingLog::AddResult::kAdded);
  EXPECT_EQ(log.held_below(1), 3u);
  ASSERT_EQ(log.add(censored(1, 3), 14), ReadingLog::AddResult::kAdded);
  EXPECT_EQ(log.held_below(1), 5u);
  // One id space: the same id is a duplicate whichever kind it claims to be.
  EXPECT_EQ(log.add(reading(1, 3)), ReadingLog::AddResult::kDuplicate);
  EXPECT_EQ(log.add(censored(1, 2)), ReadingLog::AddResult::kDuplicate);
  // readings() keeps the readings with a signal; censored() the others.
  EXPECT_EQ(log.size(), 3u);
  ASSERT_EQ(log.readings().size(), 3u);
  for (const estimation::Reading& r : log.readings()) EXPECT_FALSE(r.censored);
  ASSERT_EQ(log.censored_size(), 2u);
  ASSERT_EQ(log.censored().size(), 2u);
  EXPECT_EQ(log.censored()[0].seq, 1u);
  EXPECT_EQ(log.censored()[1].seq, 3u);
  EXPECT_EQ(log.count_of(1), 5u);
  // Relay sees both kinds in sequence order, each with its flag.
  std::array<estimation::Reading, 8> out{};
  ASSERT_EQ(log.readings_of(1, 0, out), 5u);
  for (std::uint32_t k = 0; k < 5; ++k) {
    EXPECT_EQ(out[k].seq, k);
    EXPECT_EQ(out[k].censored, k % 2 == 1) << k;
  }
  EXPECT_EQ(out[3].rssi_dbm, -93.0);
  // The arrival bound applies to censored entries too: 3 arrived at 14, after 4 (13).
  ASSERT_EQ(log.readings_of(1, 3, out, /*arrived_before=*/14), 0u);
  ASSERT_EQ(log.readings_of(1, 2, out, /*arrived_before=*/14), 1u);
  EXPECT_EQ(out[0].seq, 2u);
  std::array<int, 8> takers{};
  ASSERT_EQ(log.takers(takers), 1u);
  EXPECT_EQ(takers[0], 1);
}

TEST(ReadingLog, ATakerWithOnlyCensoredReadingsIsATaker) {
  const std::array<int, 2> team{0, 1};
  ReadingLog log(team);
  ASSERT_EQ(log.add(censored(0, 0)), ReadingLog::AddResult::kAdded);
  EXPECT_EQ(log.size(), 0u);
  EXPECT_EQ(log.held_below(0), 1u);
  std::array<int, 8> takers{};
  ASSERT_EQ(log.takers(takers), 1u);
  EXPECT_EQ(takers[0], 0);
  std::array<estimation::Reading, 2> out{};
  ASSERT_EQ(log.readings_of(0, 0, out), 1u);
  EXPECT_TRUE(out[0].censored);
}

}  // namespace
}  // namespace commap::firmware
