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

// An empty file is an error, but it has no bad row to count (it was reported as "1 bad row").
TEST(ReadingsCsv, AnEmptyFileIsAnErrorWithoutABadRow) {
  for (const char* text : {"", "\n\n", "   \n"}) {
    const auto p = parse_csv(text, CsvKind::kReadings);
    EXPECT_FALSE(p.ok());
    EXPECT_EQ(p.bad_rows, 0u);
    ASSERT_EQ(p.errors.size(), 1u);
    EXPECT_EQ(p.errors[0], "line 1: empty file: expected the header x_src,y_src,x_dst,y_dst,rssi_dbm");
  }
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

// What a building and a radio can be: a signal of 1e308, +20 or -1000 dBm, or a position of
// 1e308 m, is refused with its line (such rows made the fit print beta -inf and bound -nan).
TEST(ReadingsCsv, ValuesOutsideThePhysicalRangeAreRefusedWithTheirLines) {
  const auto p = parse_csv(
      "x_src,y_src,x_dst,y_dst,rssi_dbm\n"
      "1,2,3,4,0\n"
      "1,2,3,4,-120\n"
      "1,2,3,4,1e308\n"
      "1,2,3,4,20\n"
      "1,2,3,4,-1000\n"
      "1e308,2,3,4,-50\n"
      "-100000,2,3,100000,-50\n"
      "1,2,3,-100000.5,-50\n",
      CsvKind::kReadings);
  EXPECT_EQ(p.rows.size(), 3u);  // 0 dBm, -120 dBm and the +-1e5 m corners are readings
  ASSERT_EQ(p.errors.size(), 5u);
  EXPECT_EQ(p.errors[0], "line 4: rssi_dbm (field 5) '1e308' is outside the physical range -120..0 dBm");
  EXPECT_EQ(p.errors[1], "line 5: rssi_dbm (field 5) '20' is outside the physical range -120..0 dBm");
  EXPECT_EQ(p.errors[2], "line 6: rssi_dbm (field 5) '-1000' is outside the physical range -120..0 dBm");
  EXPECT_EQ(p.errors[3], "line 7: x_src (field 1) '1e308' is outside +-100000 m (not a position in a building)");
  EXPECT_EQ(p.errors[4], "line 9: y_dst (field 4) '-100000.5' is outside +-100000 m (not a position in a building)");
  // Pairs files carry positions only; the same bound applies.
  const auto q = parse_csv("5e5,0,1,1\n1,1,2,2\n", CsvKind::kPairs);
  ASSERT_EQ(q.errors.size(), 1u);
  EXPECT_EQ(q.errors[0], "line 1: x_src (field 1) '5e5' is outside +-100000 m (not a position in a building)");
  EXPECT_EQ(q.rows.size(), 1u);
}

// Spreadsheet exports: a UTF-8 byte order mark before the header, names in double quotes.
TEST(ReadingsCsv, ByteOrderMarkAndQuotedHeaderNamesAreAccepted) {
  const auto p = parse_csv("\xEF\xBB\xBF\"x_src\",\"y_src\",\"x_dst\",\"y_dst\",\"rssi_dbm\"\r\n1,2,3,4,-50\r\n", CsvKind::kReadings);
  ASSERT_TRUE(p.ok()) << p.errors.at(0);  // was "header has no column x_src"
  ASSERT_EQ(p.rows.size(), 1u);
  EXPECT_EQ(p.rows[0].line, 2u);
  EXPECT_DOUBLE_EQ(p.rows[0].rssi_dbm, -50.0);
  const auto q = parse_csv("\xEF\xBB\xBFx_src,y_src,x_dst,y_dst\n1,2,3,4\n", CsvKind::kPairs);
  ASSERT_TRUE(q.ok()) << q.errors.at(0);
  EXPECT_EQ(q.rows.size(), 1u);
  const auto r = parse_csv("\xEF\xBB\xBF" "1,2,3,4\n", CsvKind::kPairs);  // headerless, BOM before the data
  ASSERT_TRUE(r.ok()) << r.errors.at(0);
  EXPECT_EQ(r.rows.size(), 1u);
  // A BOM anywhere else, or a half-quoted name, is still named in the error.
  const auto bad = parse_csv("\"x_src,y_src,x_dst,y_dst,rssi_dbm\n", CsvKind::kReadings);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.errors.at(0), "line 1: header has no column x_src");
}

TEST(ReadingsCsv, AnOptionalTruthColumnIsReadInEitherKind) {
  const auto r = parse_csv("x_src,y_src,x_dst,y_dst,rssi_dbm,truth_dbm\n1,2,3,4,-50,-51.5\n", CsvKind::kReadings);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.rows[0].has_truth);
  EXPECT_DOUBLE_EQ(r.rows[0].truth_dbm, -51.5);
  EXPECT_DOUBLE_EQ(r.rows[0].rssi_dbm, -50.0);
  // Test pairs: the truth may be far below anything a radio reads.
  const auto p = parse_csv("x_src,y_src,x_dst,y_dst,truth_dbm\n1,2,3,4,-150\n", CsvKind::kPairs);
  ASSERT_TRUE(p.ok());
  EXPECT_TRUE(p.rows[0].has_truth);
  EXPECT_DOUBLE_EQ(p.rows[0].truth_dbm, -150.0);
  // Without the column (or without a header) there is no truth.
  EXPECT_FALSE(parse_csv("1,2,3,4,-60\n", CsvKind::kPairs).rows.at(0).has_truth);
  EXPECT_FALSE(parse_csv("x_src,y_src,x_dst,y_dst,rssi_dbm\n1,2,3,4,-60\n", CsvKind::kReadings).rows.at(0).has_truth);
  // Bad values are errors with their lines.
  const auto bad = parse_csv("x_src,y_src,x_dst,y_dst,truth_dbm\n1,2,3,4,x\n1,2,3,4,-400\n1,2,3,4,inf\n", CsvKind::kPairs);
  ASSERT_EQ(bad.errors.size(), 3u);
  EXPECT_EQ(bad.errors[0], "line 2: truth_dbm (field 5) 'x' is not a number");
  EXPECT_EQ(bad.errors[1], "line 3: truth_dbm (field 5) '-400' is outside -300..50 dBm");
  EXPECT_EQ(bad.errors[2], "line 4: truth_dbm (field 5) 'inf' is not finite");
  const auto twice = parse_csv("x_src,y_src,x_dst,y_dst,truth_dbm,truth_dbm\n", CsvKind::kPairs);
  EXPECT_EQ(twice.errors.at(0), "line 1: column truth_dbm appears twice");
}

}  // namespace
}  // namespace commap::tools
