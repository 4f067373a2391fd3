// commap-map score end to end, with the test data it scores: commap-world sample --signal
// realistic, --truth and --truth-pairs. The metrics are checked against the same formulas
// applied to commap-map predict's output, and the errors name their input.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/tools/run_tool.hpp"

namespace commap::test {
namespace {

std::vector<std::vector<double>> rows_of(const std::string& csv, std::string* header = nullptr) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(csv);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (first) {
      first = false;
      if (header != nullptr) *header = line;
      continue;
    }
    std::vector<double> r;
    std::istringstream f(line);
    std::string v;
    while (std::getline(f, v, ',')) r.push_back(std::stod(v));
    rows.push_back(r);
  }
  return rows;
}

// "key value" lines of score's output.
std::map<std::string, double> metrics(const std::string& out) {
  std::map<std::string, double> m;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    const auto sp = line.find(' ');
    if (sp == std::string::npos) continue;
    const std::string key = line.substr(0, sp), v = line.substr(sp + 1);
    if (v.find_first_not_of("-0123456789.") == std::string::npos && !v.empty() && v != "-") m[key] = std::stod(v);
  }
  return m;
}

class Score : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("score");
    const ScratchDir& d = *dir_;
    ASSERT_EQ(run_tool("commap-world", "sample --env office --signal realistic --pairs 600 --seed 1 -o " + d("train.csv")).status, 0);
    ASSERT_EQ(run_tool("commap-world", "sample --env office --signal realistic --pairs 1500 --seed 2 --truth-pairs -o " + d("test.csv")).status, 0);
    const ToolRun fit = run_tool("commap-map", "fit --data " + d("train.csv") + " --env office --budget-ms 2000 -o " + d("m.cmap"));
    ASSERT_EQ(fit.status, 0) << fit.out;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static ScratchDir* dir_;
};
ScratchDir* Score::dir_ = nullptr;

TEST_F(Score, TruthPairsKeepEveryPairWithItsTruth) {
  const ScratchDir& d = *dir_;
  std::string header;
  const auto rows = rows_of(slurp(d("test.csv")), &header);
  EXPECT_EQ(header, "x_src,y_src,x_dst,y_dst,truth_dbm");
  ASSERT_EQ(rows.size(), 1500u);
  int below = 0;
  for (const auto& r : rows) {
    ASSERT_EQ(r.size(), 5u);
    EXPECT_LE(std::hypot(r[0] - r[2], r[1] - r[3]), 50.0 + 1e-3);
    below += r[4] < -93.0 ? 1 : 0;
  }
  // Test pairs below the cutoff stay (the Brier score needs the pairs without a link).
  EXPECT_GT(below, 100);
  EXPECT_LT(below, 1400);
}

TEST_F(Score, TruthColumnLeavesTheReadingsAsTheyWere) {
  const ScratchDir& d = *dir_;
  ASSERT_EQ(run_tool("commap-world", "sample --env office --signal realistic --pairs 2000 --seed 1 --truth -o " + d("t.csv")).status, 0);
  ASSERT_EQ(run_tool("commap-world", "sample --env office --signal realistic --pairs 2000 --seed 1 -o " + d("n.csv")).status, 0);
  std::string header;
  const auto with = rows_of(slurp(d("t.csv")), &header), without = rows_of(slurp(d("n.csv")));
  EXPECT_EQ(header, "x_src,y_src,x_dst,y_dst,rssi_dbm,truth_dbm");
  ASSERT_EQ(with.size(), without.size());
  double ss = 0;
  for (std::size_t i = 0; i < with.size(); ++i) {
    for (int k = 0; k < 5; ++k) EXPECT_EQ(with[i][static_cast<std::size_t>(k)], without[i][static_cast<std::size_t>(k)]);
    const double e = with[i][4] - with[i][5];
    ss += e * e;
  }
  // The readings scatter around the truth by the preset's 2 dB noise (a little less: readings
  // below the cutoff are dropped, which trims the low tail).
  const double sd = std::sqrt(ss / static_cast<double>(with.size()));
  EXPECT_GT(sd, 1.8);
  EXPECT_LT(sd, 2.1);
  // The fit ignores the extra column.
  EXPECT_EQ(run_tool("commap-map", "fit --data " + d("t.csv") + " --env office --budget-ms 500 -o " + d("t.cmap")).status, 0);
  // And score takes a readings file with a truth column (the readings' column is ignored).
  const ToolRun s = run_tool("commap-map", "score " + d("m.cmap") + " --data " + d("t.csv"));
  EXPECT_EQ(s.status, 0) << s.out;
  EXPECT_NE(s.out.find("pairs " + std::to_string(with.size()) + ", "), std::string::npos) << s.out;
}

TEST_F(Score, MetricsAreThoseOfPredictsOutput) {
  const ScratchDir& d = *dir_;
  const ToolRun s = run_tool("commap-map", "score " + d("m.cmap") + " --data " + d("test.csv"));
  ASSERT_EQ(s.status, 0) << s.out;
  const auto m = metrics(s.out);
  for (const char* k : {"rmse_db", "mean_std_db", "cover68", "cover95", "mlpd", "brier"}) ASSERT_TRUE(m.count(k)) << k << "\n" << s.out;
  const ToolRun p = run_tool("commap-map", "predict " + d("m.cmap") + " --pairs " + d("test.csv"));
  ASSERT_EQ(p.status, 0) << p.out;
  const auto pred = rows_of(p.out), truth = rows_of(slurp(d("test.csv")));
  ASSERT_EQ(pred.size(), truth.size());
  double se = 0, sds = 0, lpd = 0, brier = 0;
  int n = 0, in68 = 0, in95 = 0;
  for (std::size_t i = 0; i < pred.size(); ++i) {
    const double mu = pred[i][0], sd = pred[i][1], t = truth[i][4];
    // The default kernel is reciprocal: the same prediction both ways, one event.
    const double pl = sd > 0 ? 0.5 * std::erfc((-93.0 - mu) / (sd * std::sqrt(2.0))) : (mu >= -93.0 ? 1.0 : 0.0);
    const double y = t >= -93.0 ? 1.0 : 0.0;
    brier += (pl - y) * (pl - y);
    if (t < -93.0) continue;
    ++n;
    const double e = mu - t, v = std::max(sd * sd, 1e-6);
    se += e * e;
    sds += sd;
    in68 += std::fabs(e) <= sd;
    in95 += std::fabs(e) <= 1.96 * sd;
    lpd += -0.5 * std::log(2 * M_PI * v) - 0.5 * e * e / v;
  }
  // predict prints three decimals: agreement to that rounding.
  EXPECT_NEAR(m.at("rmse_db"), std::sqrt(se / n), 0.002);
  EXPECT_NEAR(m.at("mean_std_db"), sds / n, 0.002);
  EXPECT_NEAR(m.at("cover68"), static_cast<double>(in68) / n, 0.003);
  EXPECT_NEAR(m.at("cover95"), static_cast<double>(in95) / n, 0.003);
  EXPECT_NEAR(m.at("mlpd"), lpd / n, 0.01 * std::fabs(lpd / n) + 0.005);
  EXPECT_NEAR(m.at("brier"), brier / static_cast<double>(pred.size()), 0.002);
  EXPECT_NE(s.out.find("P(both ways) = P(one way)"), std::string::npos) << s.out;
  EXPECT_NE(s.out.find("pairs 1500, " + std::to_string(n) + " with a link"), std::string::npos) << s.out;
  // The realistic signal is not the map-aware mean's model: the error is dB-sized. The 95 %
  // interval was too narrow (issue 10's finding); with the local correction counting unresolved
  // structure as latent variance and the wall pieces' offsets it holds issue 10's 80 % without
  // being vacuous.
  EXPECT_GT(m.at("rmse_db"), 1.5);
  EXPECT_GE(m.at("cover95"), 0.8);
  EXPECT_LT(m.at("cover95"), 0.99);
  EXPECT_LE(m.at("cover68"), m.at("cover95"));
}

TEST_F(Score, AllPairsScoresThePairsWithoutALinkToo) {
  const ScratchDir& d = *dir_;
  const ToolRun a = run_tool("commap-map", "score " + d("m.cmap") + " --data " + d("test.csv"));
  const ToolRun b = run_tool("commap-map", "score " + d("m.cmap") + " --data " + d("test.csv") + " --all-pairs");
  ASSERT_EQ(b.status, 0) << b.out;
  const auto ma = metrics(a.out), mb = metrics(b.out);
  EXPECT_NE(b.out.find("over all pairs"), std::string::npos);
  // Below the cutoff there are no readings, so the map knows least there: a larger error.
  EXPECT_GT(mb.at("rmse_db"), ma.at("rmse_db"));
  EXPECT_EQ(mb.at("brier"), ma.at("brier"));
  // A stricter threshold makes fewer links.
  const ToolRun c = run_tool("commap-map", "score " + d("m.cmap") + " --data " + d("test.csv") + " --threshold -80");
  ASSERT_EQ(c.status, 0) << c.out;
  EXPECT_NE(c.out.find("(truth >= -80 dBm)"), std::string::npos) << c.out;
}

TEST_F(Score, ScoresTheSeedsModelNearlyExactly) {
  // On the seed's own signal the map-aware mean is the truth's form: a small error.
  const ScratchDir& d = *dir_;
  ASSERT_EQ(run_tool("commap-world", "sample --env office --pairs 600 --seed 1 -o " + d("ptrain.csv")).status, 0);
  ASSERT_EQ(run_tool("commap-world", "sample --env office --pairs 1000 --seed 2 --truth-pairs -o " + d("ptest.csv")).status, 0);
  ASSERT_EQ(run_tool("commap-map", "fit --data " + d("ptrain.csv") + " --env office --budget-ms 2000 -o " + d("p.cmap")).status, 0);
  const ToolRun s = run_tool("commap-map", "score " + d("p.cmap") + " --data " + d("ptest.csv"));
  ASSERT_EQ(s.status, 0) << s.out;
  const auto m = metrics(s.out);
  EXPECT_LT(m.at("rmse_db"), 0.5);
  EXPECT_LT(m.at("brier"), 0.05);
}

// predict refuses a file without pairs as score does: an empty file, /dev/null, a header only.
TEST_F(Score, PredictOnAFileWithoutPairsIsRefusedAsScoreIs) {
  const ScratchDir& d = *dir_;
  spit(d("nothing.csv"), "");
  spit(d("header.csv"), "x_src,y_src,x_dst,y_dst\n");
  for (const std::string& f : {d("nothing.csv"), d("header.csv"), std::string("/dev/null")}) {
    const ToolRun r = run_tool("commap-map", "predict " + d("m.cmap") + " --pairs " + f);
    EXPECT_EQ(r.status, 1) << f << "\n" << r.out;
    EXPECT_NE(r.out.find(f + ": no pairs"), std::string::npos) << r.out;
  }
}

TEST_F(Score, BadInputIsNamed) {
  const ScratchDir& d = *dir_;
  // A readings file without a truth column.
  ToolRun r = run_tool("commap-map", "score " + d("m.cmap") + " --data " + d("train.csv"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find(d("train.csv") + ": no truth_dbm column"), std::string::npos) << r.out;
  // A bad truth value, with its line.
  spit(d("bad.csv"), "x_src,y_src,x_dst,y_dst,truth_dbm\n10,5,20,5,-60\n10,5,30,5,abc\n10,5,30,5,-999\n");
  r = run_tool("commap-map", "score " + d("m.cmap") + " --data " + d("bad.csv"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("line 3: truth_dbm (field 5) 'abc' is not a number"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("line 4: truth_dbm (field 5) '-999' is outside -300..50 dBm"), std::string::npos) << r.out;
  // A header-only file.
  spit(d("empty.csv"), "x_src,y_src,x_dst,y_dst,truth_dbm\n");
  r = run_tool("commap-map", "score " + d("m.cmap") + " --data " + d("empty.csv"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("no pairs"), std::string::npos) << r.out;
  // Missing files.
  r = run_tool("commap-map", "score " + d("none.cmap") + " --data " + d("test.csv"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("none.cmap"), std::string::npos) << r.out;
  r = run_tool("commap-map", "score " + d("m.cmap") + " --data " + d("none.csv"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("none.csv"), std::string::npos) << r.out;
  // Usage errors.
  EXPECT_EQ(run_tool("commap-map", "score " + d("m.cmap")).status, 2);
  EXPECT_EQ(run_tool("commap-map", "score " + d("m.cmap") + " --data " + d("test.csv") + " --threshold nan").status, 2);
  EXPECT_EQ(run_tool("commap-map", "score " + d("m.cmap") + " --data " + d("test.csv") + " --threshold -1e9").status, 2);
  EXPECT_EQ(run_tool("commap-map", "score " + d("m.cmap") + " --data " + d("test.csv") + " --env nowhere").status, 2);
}

TEST(WorldSignalSettings, RealisticPresetAndItsKeys) {
  const ScratchDir d("signal-settings");
  ToolRun r = run_tool("commap-world", "sample --env office --signal realistic --signal shadow_sd_db=0 --signal missing_obstacles=5 --pairs 50 --truth -o " + d("a.csv"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("realistic signal"), std::string::npos) << r.out;
  r = run_tool("commap-world", "sample --env office --signal preset=realistic --pairs 50 -o " + d("b.csv"));
  EXPECT_EQ(r.status, 0) << r.out;
  // A realistic key without the preset, a bad value, an unknown preset: usage errors, named.
  r = run_tool("commap-world", "sample --env office --signal shadow_sd_db=3 --pairs 5 -o " + d("c.csv"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("give --signal realistic first"), std::string::npos) << r.out;
  r = run_tool("commap-world", "sample --env office --signal realistic --signal shadow_length_m=-1 --pairs 5 -o " + d("c.csv"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("signal.shadow_length_m: must be a number > 0"), std::string::npos) << r.out;
  r = run_tool("commap-world", "sample --env office --signal foo --pairs 5 -o " + d("c.csv"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("must be one of paper (= 50m), 20m, realistic"), std::string::npos) << r.out;
  EXPECT_EQ(run_tool("commap-world", "sample --env office --truth --truth-pairs --pairs 5 -o " + d("c.csv")).status, 2);
  // A later preset replaces the realistic one (and its keys).
  r = run_tool("commap-world", "sample --env office --signal realistic --signal paper --pairs 5 -o " + d("c.csv"));
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("seed's signal model"), std::string::npos) << r.out;
  // The seed's keys still refine the realistic preset.
  r = run_tool("commap-world", "sample --env office --signal realistic --signal noise_sigma_db=0 --signal shadow_sd_db=0 --pairs 200 --truth -o " + d("d.csv"));
  ASSERT_EQ(r.status, 0) << r.out;
  for (const auto& row : rows_of(slurp(d("d.csv")))) {
    if (row[5] > -10.0) continue;  // clamped
    EXPECT_NEAR(row[4], row[5], 0.006);  // no noise: the reading is the truth (to the digits written)
  }
  // info describes it, and its linked fraction is the realistic signal's (lower than the seed's).
  r = run_tool("commap-world", "info --env office --signal realistic --pairs 500");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("realistic    48 wall pieces"), std::string::npos) << r.out;
  const ToolRun seed = run_tool("commap-world", "info --env office --pairs 500");
  auto linked = [](const std::string& out) { return std::stod(out.substr(out.find("linked ") + 7)); };
  EXPECT_LT(linked(r.out), linked(seed.out) - 10.0);
  // render draws the realistic signal too.
  r = run_tool("commap-world", "render --env office --signal realistic --source 10,5 -o " + d("r.png"));
  EXPECT_EQ(r.status, 0) << r.out;
}

}  // namespace
}  // namespace commap::test
