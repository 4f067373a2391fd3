// commap-sim's outputs (tools/commap-sim/outputs.hpp): metrics.csv's header and fixed format,
// summary.json's fields and escaping, the pictures as PNGs, and writes that fail naming the file.
#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "common/file_io.hpp"
#include "planning/environments.hpp"
#include "planning/map_image.hpp"
#include "tests/tools/run_tool.hpp"
#include "tools/commap-sim/outputs.hpp"
#include "tools/lib/json.hpp"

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
  s.final_eval.mean_std_db = 1.234567;  // written to 4 decimals
  s.final_eval.rmse_link_db = std::numeric_limits<double>::quiet_NaN();  // no linked pair: null
  const std::string text = format_summary_json(s);
  EXPECT_EQ(text.front(), '{');
  EXPECT_EQ(text.substr(text.size() - 2), "}\n");
  EXPECT_NE(text.find("\n  \"settings\": {"), std::string::npos) << text;  // two-space indents
  // One object that parses, with every key in the order it is written.
  const tools::Json j = tools::Json::parse(text, nullptr, false);
  ASSERT_TRUE(j.is_object()) << text;
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"settings", "final", "robots", "medium", "planning_jobs", "team_map_fits",
                                            "team_map_fit_wall_s", "last_fit_wall_s", "steps", "wall_s", "speedup"}));
  const tools::Json& set = j.at("settings");
  EXPECT_EQ(set.at("env"), "office \"copy\"");
  EXPECT_EQ(set.at("kill"), tools::Json::parse(R"([{"robot": 1, "minute": 2.5}])"));
  EXPECT_EQ(set.at("signal"), tools::Json::parse(R"(["20m"])"));
  for (const char* k : {"env_yaml", "robots", "strategy", "minutes", "seed", "signal_file", "loss", "pose_noise_m", "out",
                        "fit_evaluations", "first_fit_evaluations", "mean"})
    EXPECT_TRUE(set.contains(k)) << k;
  const tools::Json& fin = j.at("final");
  EXPECT_EQ(fin.at("t_s"), 130.0);
  EXPECT_EQ(fin.at("rmse_db"), 3.25);
  EXPECT_EQ(fin.at("mean_std_db"), 1.2346);
  EXPECT_TRUE(fin.at("rmse_link_db").is_null());
  EXPECT_EQ(fin.at("readings"), 321);
  ASSERT_EQ(j.at("robots").size(), 1u);
  const tools::Json& r0 = j.at("robots").at(0);
  EXPECT_EQ(r0.at("role"), "follower");
  EXPECT_EQ(r0.at("mode"), "stopped");
  EXPECT_EQ(r0.at("killed"), true);
  EXPECT_EQ(r0.at("killed_at_min"), 2.5);
  EXPECT_EQ(r0.at("off_free_space_s"), 1.25);
  EXPECT_EQ(r0.at("counters").at("polls_sent"), 44);
  EXPECT_EQ(r0.at("counters").size(), 34u);
  for (const char* k : {"destinations", "configurations", "probes_sent", "acks_repeated"}) EXPECT_TRUE(r0.at("counters").contains(k)) << k;
  EXPECT_EQ(r0.at("time").size(), 6u);
  EXPECT_EQ(j.at("medium").at("lost"), 9);
  EXPECT_EQ(j.at("planning_jobs"), 7);
  EXPECT_EQ(j.at("wall_s"), 13.0);
  EXPECT_EQ(j.at("speedup"), 10.0);
  // A robot not killed has no killed_at_min.
  s.robots[0].killed = false;
  EXPECT_FALSE(tools::Json::parse(format_summary_json(s)).at("robots").at(0).contains("killed_at_min"));
  // Bytes that are not UTF-8 (a path's) are replaced, not thrown on.
  s.options.out_dir = "out\xff";
  EXPECT_EQ(tools::Json::parse(format_summary_json(s)).at("settings").at("out"), "out\xef\xbf\xbd");
}

TEST(SimOutputs, PicturesArePngsAndAFailedWriteNamesTheFile) {
  commap::test::ScratchDir dir("sim-out");
  const auto rs = rows();
  ASSERT_TRUE(write_metrics_png(dir("metrics.png"), rs));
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
  ASSERT_TRUE(write_map_png(dir("map.png"), *w, *map, {2, 2}, tr));
  bytes = read_file(dir("map.png"), 1 << 26);
  ASSERT_TRUE(bytes.ok());
  img = planning::decode_png(bytes.value(), "map.png");
  ASSERT_TRUE(img.ok());
  EXPECT_GT(img.value().width, w->grid().width());
  // Writing where a folder is fails and says where.
  const Status e = write_text(dir(""), "x");
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find(dir("")), std::string::npos) << e.error().message;
  const Status png = write_metrics_png(dir("no/such/folder/m.png"), rs);
  ASSERT_FALSE(png);
  EXPECT_NE(png.error().message, "");
  EXPECT_TRUE(write_text(dir("a.csv"), "hello\n").ok());
  EXPECT_EQ(commap::test::slurp(dir("a.csv")), "hello\n");
}

}  // namespace
