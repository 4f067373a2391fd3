// commap-sim's outputs (tools/commap-sim/outputs.hpp): metrics.csv's header and fixed format,
// summary.json's fields and escaping, the pictures as PNGs, and writes that fail naming the file.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/file_io.hpp"
#include "planning/environments.hpp"
#include "planning/map_image.hpp"
#include "tests/tools/run_tool.hpp"
#include "tools/commap-sim/outputs.hpp"

namespace {

using namespace commap;
using namespace commap::sim;

std::vector<MetricsRow> rows() {
  std::vector<MetricsRow> r;
  for (int i = 1; i <= 4; ++i) {
    MetricsRow m;
    m.t_s = 30.0 * i;
    m.rmse_db = 8.0 / i;
    m.mean_std_db = 5.0 / i;
    m.cover95 = 0.2 * i;
    m.readings = static_cast<std::size_t>(100 * i);
    m.distance_m = 12.5 * i;
    m.fit_s = 0.001234567 * i;
    if (i % 2 == 0) {  // the others have no test pair with a link: empty fields
      m.rmse_link_db = 4.0 / i;
      m.brier = 0.05 * i;
    }
    r.push_back(m);
  }
  return r;
}

TEST(SimOutputs, MetricsCsvHasTheIssuesHeaderAndOneFixedFormatLinePerRow) {
  const std::string csv = format_metrics_csv(rows());
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t_s,rmse_db,mean_std_db,cover95,readings,distance_m,fit_s,rmse_link_db,brier");
  EXPECT_NE(csv.find("\n30.0,8.0000,5.0000,0.2000,100,12.500,0.001235,,\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n120.0,2.0000,1.2500,0.8000,400,50.000,0.004938,1.0000,0.20000\n"), std::string::npos) << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
  EXPECT_EQ(format_metrics_csv({}), "t_s,rmse_db,mean_std_db,cover95,readings,distance_m,fit_s,rmse_link_db,brier\n");
}

TEST(SimOutputs, JsonStringsAreEscaped) {
  EXPECT_EQ(json_string("a\"b\\c\nd\x01"), "\"a\\\"b\\\\c\\nd\\u0001\"");
}

TEST(SimOutputs, SummaryJsonHoldsSettingsFinalMetricsRobotsAndWallTime) {
  RunSummary s;
  s.options.env = "office \"copy\"";
  s.options.kills = {{1, 2.5}};
  s.options.signal_settings = {"20m"};
  s.mission_s = 130.0;
  s.wall_s = 13.0;
  s.final_eval = {3.25, 1.5};
  s.final_readings = 321;
  s.jobs = 7;
  s.medium.lost = 9;
  RobotSummary r;
  r.id = 1;
  r.role = "follower";
  r.mode = "stopped";
  r.killed = true;
  r.killed_at_min = 2.5;
  r.counters.polls_sent = 44;
  r.off_free_space_s = 1.25;
  s.robots = {r};
  const std::string j = format_summary_json(s);
  for (const char* want : {"\"settings\": {", "\"env\": \"office \\\"copy\\\"\"", "\"kill\": [{\"robot\": 1, \"minute\": 2.5}]",
                           "\"signal\": [\"20m\"]", "\"rmse_db\": 3.2500", "\"readings\": 321", "\"role\": \"follower\"",
                           "\"killed\": true", "\"killed_at_min\": 2.5", "\"off_free_space_s\": 1.25", "\"polls_sent\": 44", "\"lost\": 9",
                           "\"planning_jobs\": 7", "\"wall_s\": 13.000", "\"speedup\": 10.00"})
    EXPECT_NE(j.find(want), std::string::npos) << want << "\n" << j;
  // Balanced braces and brackets, one object.
  int depth = 0, min_depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (in_string) {
      if (j[i] == '\\') ++i;
      else if (j[i] == '"') in_string = false;
      continue;
    }
    if (j[i] == '"') in_string = true;
    if (j[i] == '{' || j[i] == '[') ++depth;
    if (j[i] == '}' || j[i] == ']') --depth;
    if (i > 0 && i + 2 < j.size()) min_depth = std::min(min_depth, depth);
  }
  EXPECT_EQ(depth, 0);
  EXPECT_EQ(j.front(), '{');
  EXPECT_EQ(j.substr(j.size() - 2), "}\n");
}

TEST(SimOutputs, PicturesArePngsAndAFailedWriteNamesTheFile) {
  commap::test::ScratchDir dir("sim-out");
  const auto rs = rows();
  ASSERT_EQ(write_metrics_png(dir("metrics.png"), rs), "");
  auto bytes = read_file(dir("metrics.png"), 1 << 24);
  ASSERT_TRUE(bytes.ok());
  auto img = planning::decode_png(bytes.value(), "metrics.png");
  ASSERT_TRUE(img.ok());
  EXPECT_EQ(img.value().width, 900);
  // The map picture: the prior map of an office world with two short trajectories.
  WorldSettings ws;
  ws.test_pairs = 10;
  auto created = SimWorld::create(planning::load_environment("office").value(), hal::fake::paper_signal_params(), ws);
  ASSERT_TRUE(created) << created.error().message;
  auto w = std::move(created.value());
  estimation::ModelConfig mc;
  mc.inducing = 8;
  auto map = estimation::CommMap::create(mc);
  const std::vector<std::vector<Vec2>> tr = {{{2, 2}, {10, 2}, {10, 10}}, {{3, 2}, {3, 8}}};
  ASSERT_EQ(write_map_png(dir("map.png"), *w, *map, {2, 2}, tr), "");
  bytes = read_file(dir("map.png"), 1 << 26);
  ASSERT_TRUE(bytes.ok());
  img = planning::decode_png(bytes.value(), "map.png");
  ASSERT_TRUE(img.ok());
  EXPECT_GT(img.value().width, w->grid().width());
  // Writing where a folder is fails and says where.
  const std::string e = write_text(dir(""), "x");
  EXPECT_NE(e.find(dir("")), std::string::npos) << e;
  EXPECT_NE(write_metrics_png(dir("no/such/folder/m.png"), rs), "");
  EXPECT_EQ(write_text(dir("a.csv"), "hello\n"), "");
  EXPECT_EQ(commap::test::slurp(dir("a.csv")), "hello\n");
}

}  // namespace
