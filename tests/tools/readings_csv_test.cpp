// The readings and pairs CSV parser: accepted forms and every rejected row with its line.
#include <gtest/gtest.h>

#include "tools/lib/readings_csv.hpp"

namespace commap::tools {
namespace {

using namespace commap::estimation;

TEST(ReadingsCsv, ParsesReadingsWithAndWithoutIds) {
  const auto p = parse_csv("x_src,y_src,x_dst,y_dst,rssi_dbm\n1,2,3,4,-50.5\r\n\n5, 6 ,7,8,-60\n", CsvKind::kReadings);
  ASSERT_TRUE(p.ok()) << p.errors[0];
  ASSERT_EQ(p.rows.size(), 2u);
  EXPECT_DOUBLE_EQ(p.rows[1].pair.src.y, 6.0);
  EXPECT_DOUBLE_EQ(p.rows[0].rssi_dbm, -50.5);
  EXPECT_EQ(p.rows[1].line, 4u);
  EXPECT_FALSE(p.rows[0].has_id);
  const auto q = parse_csv("robot,seq,rssi_dbm,x_src,y_src,x_dst,y_dst,note\n3,17,-70,1,2,3,4,hello\n", CsvKind::kReadings);
  ASSERT_TRUE(q.ok()) << q.errors[0];
  EXPECT_TRUE(q.rows[0].has_id);
  EXPECT_EQ(q.rows[0].robot, 3);
  EXPECT_EQ(q.rows[0].seq, 17u);
  EXPECT_DOUBLE_EQ(q.rows[0].rssi_dbm, -70.0);
  EXPECT_DOUBLE_EQ(q.rows[0].pair.dst.y, 4.0);
}

TEST(ReadingsCsv, EveryBadRowIsReportedWithItsLine) {
  const auto p = parse_csv(
      "x_src,y_src,x_dst,y_dst,rssi_dbm\n"
      "1,2,3,4,-50\n"
      "1,2,3,4\n"
      "1,2,x,4,-50\n"
      "1,2,3,4,nan\n"
      "1,2,3,4,-50,9\n"
      "1,2,3,4,1e999\n",
      CsvKind::kReadings);
  EXPECT_EQ(p.error_count, 5u);
  EXPECT_EQ(p.bad_rows, 5u);
  EXPECT_EQ(p.rows.size(), 1u);
  const auto two = parse_csv("x_src,y_src,x_dst,y_dst,rssi_dbm\n1,,x,4,-50\n", CsvKind::kReadings);
  EXPECT_EQ(two.error_count, 2u);  // both bad fields of the row are named
  EXPECT_EQ(two.bad_rows, 1u);
  ASSERT_EQ(p.errors.size(), 5u);
  EXPECT_EQ(p.errors[0], "line 3: expected 5 fields, got 4");
  EXPECT_EQ(p.errors[1], "line 4: x_dst (field 3) 'x' is not a number");
  EXPECT_EQ(p.errors[2], "line 5: rssi_dbm (field 5) 'nan' is not finite");
  EXPECT_EQ(p.errors[3], "line 6: expected 5 fields, got 6");
  EXPECT_EQ(p.errors[4], "line 7: rssi_dbm (field 5) '1e999' is not finite");
}

TEST(ReadingsCsv, HeaderProblemsAreErrors) {
  EXPECT_EQ(parse_csv("", CsvKind::kReadings).errors.at(0), "line 1: empty file: expected the header x_src,y_src,x_dst,y_dst,rssi_dbm");
  EXPECT_EQ(parse_csv("1,2,3,4,5\n", CsvKind::kReadings).errors.at(0), "line 1: expected the header x_src,y_src,x_dst,y_dst,rssi_dbm, got a data row");
  EXPECT_EQ(parse_csv("x_src,y_src,x_dst,rssi_dbm\n", CsvKind::kReadings).errors.at(0), "line 1: header has no column y_dst");
  EXPECT_EQ(parse_csv("x_src,y_src,x_dst,y_dst,rssi_dbm,robot\n", CsvKind::kReadings).errors.at(0), "line 1: header has only one of robot and seq");
  EXPECT_EQ(parse_csv("x_src,y_src,y_dst,x_dst\n", CsvKind::kPairs).errors.at(0), "line 1: header column 3 is 'y_dst', expected x_dst");
  const auto ids = parse_csv("x_src,y_src,x_dst,y_dst,rssi_dbm,robot,seq\n1,2,3,4,-5,70000,1\n", CsvKind::kReadings);
  EXPECT_EQ(ids.errors.at(0), "line 2: robot '70000' is not an integer 0..65535");
}

TEST(ReadingsCsv, PairsTakeTheFirstFourColumnsWithOrWithoutHeader) {
  const auto a = parse_csv("x_src,y_src,x_dst,y_dst,rssi_dbm\n1,2,3,4,-50\n5,6,7,8,-40\n", CsvKind::kPairs);
  ASSERT_TRUE(a.ok());
  ASSERT_EQ(a.rows.size(), 2u);
  EXPECT_DOUBLE_EQ(a.rows[1].pair.dst.x, 7.0);
  const auto b = parse_csv("1,2,3,4\n5,6,7,8\n", CsvKind::kPairs);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b.rows.size(), 2u);
  const auto c = parse_csv("1,2,3,4\n5,6,7\n", CsvKind::kPairs);
  EXPECT_EQ(c.errors.at(0), "line 2: expected 4 fields, got 3");
  const auto d = parse_csv("1,2,3\n", CsvKind::kPairs);
  EXPECT_EQ(d.errors.at(0), "line 1: expected at least 4 fields, got 3");
}

TEST(ReadingsCsv, MessagesAreCappedButAllErrorsCounted) {
  std::string text = "x_src,y_src,x_dst,y_dst,rssi_dbm\n";
  for (int i = 0; i < 100; ++i) text += "1,2,3\n";
  const auto p = parse_csv(text, CsvKind::kReadings, 10);
  EXPECT_EQ(p.error_count, 100u);
  EXPECT_EQ(p.errors.size(), 10u);
}

}  // namespace
}  // namespace commap::tools
