// Tests of the signal model (planning/signal_model.hpp) against values computed by hand, and of
// its parameter files and command-line settings (planning/signal_params.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "hal/fake/signal_model.hpp"
#include "hal/fake/signal_params.hpp"
#include "tests/planning/geometry_test_maps.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::hal::fake {
namespace {

using namespace commap::planning;

TEST(SignalModel, PaperValuesByHand) {
  const SignalParams p = paper_signal_params();
  EXPECT_DOUBLE_EQ(p.p_d0_dbm, -38.0);
  EXPECT_DOUBLE_EQ(p.range_m, 50.0);
  // -38 - 23 log10(10) = -61
  EXPECT_NEAR(mean_signal_dbm(p, 10.0, 0), -61.0, 1e-12);
  EXPECT_NEAR(mean_signal_dbm(p, 10.0, 2), -61.0 - 6.74, 1e-12);
  EXPECT_NEAR(mean_signal_dbm(p, 10.0, 7), -61.0 - 5 * 3.37, 1e-12);  // at most 5 walls
  EXPECT_NEAR(mean_signal_dbm(p, 0.5, 0), -38.0, 1e-12);              // closer than d0: as at d0
  EXPECT_NEAR(mean_signal_dbm(p, 100.0, 0), -84.0, 1e-12);
  // 50 m behind 5 walls: -38 - 23 * 1.698970004 - 16.85 = -93.926 < -93: no link.
  EXPECT_NEAR(mean_signal_dbm(p, 50.0, 5), -93.92631, 1e-5);
  EXPECT_FALSE(link_exists(p, 50.0, 5, -1, -1));
  // 40 m behind 5 walls: -38 - 23 * 1.602059991 - 16.85 = -91.697: a link.
  EXPECT_NEAR(mean_signal_dbm(p, 40.0, 5), -91.69738, 1e-5);
  EXPECT_TRUE(link_exists(p, 40.0, 5, -1, -1));
}

TEST(SignalModel, Range20Preset) {
  const SignalParams p = *signal_params_preset("20m");
  EXPECT_DOUBLE_EQ(p.path_loss, 4.1);
  EXPECT_DOUBLE_EQ(p.wall_factor_db, 2.0);
  // -38 - 41 log10(20) = -91.342
  EXPECT_NEAR(mean_signal_dbm(p, 20.0, 0), -91.34223, 1e-5);
  EXPECT_TRUE(link_exists(p, 20.0, 0, -1, -1));
  EXPECT_FALSE(link_exists(p, 20.0, 1, -1, -1));
  EXPECT_FALSE(signal_params_preset("30m").has_value());
}

TEST(SignalModel, TransmitOffsetsMakeLinksAsymmetric) {
  SignalParams p;
  p.tx_offset_db[0] = 0.0;
  p.tx_offset_db[1] = -2.0;
  // -38 - 23 log10(60) = -78.89748; 4 walls: -92.37748; robot 1 is received 2 dB weaker.
  EXPECT_NEAR(mean_received_dbm(p, 60.0, 4, 0), -92.37748, 1e-5);
  EXPECT_NEAR(mean_received_dbm(p, 60.0, 4, 1), -94.37748, 1e-5);
  EXPECT_FALSE(link_exists(p, 60.0, 4, 0, 1));
  EXPECT_TRUE(link_exists(p, 60.0, 4, 0, 0));
  EXPECT_EQ(p.tx_offset(-1), 0.0);
  EXPECT_EQ(p.tx_offset(kMaxSignalRobots), 0.0);
}

TEST(SignalModel, NoiseCutoffAndClamp) {
  const SignalParams p;
  EXPECT_NEAR(*noisy_reading(p, -50.0, 1.5), -48.5, 1e-12);
  EXPECT_FALSE(noisy_reading(p, -92.5, -1.0).has_value());  // -93.5: no reading at all
  EXPECT_NEAR(*noisy_reading(p, -93.0, 0.0), -93.0, 1e-12);  // at the cutoff: still heard
  EXPECT_NEAR(*noisy_reading(p, -9.0, 0.0), -10.0, 1e-12);   // clamped
  EXPECT_FALSE(noisy_reading(p, NAN, 0.0).has_value());
  SignalParams loud = p;
  loud.noise_sigma_db = 3.0;
  EXPECT_NEAR(*noisy_reading(loud, -60.0, -2.0), -66.0, 1e-12);
}

TEST(NormalSource, DeterministicAndStandard) {
  NormalSource a(5), b(5), c(6);
  double sum = 0, sq = 0;
  bool differs = false;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = a.next();
    ASSERT_EQ(x, b.next());
    differs |= x != c.next();
    sum += x;
    sq += x * x;
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sq / n, 1.0, 0.01);
  SignalParams p;
  draw_tx_offsets(p, 2.0, 9);
  double spread = 0;
  for (double o : p.tx_offset_db) spread += std::fabs(o);
  EXPECT_GT(spread, 0.0);
  SignalParams q;
  draw_tx_offsets(q, 2.0, 9);
  EXPECT_EQ(p.tx_offset_db, q.tx_offset_db);
}

TEST(SignalWorld, CountsWallsOnTheMap) {
  OccupancyGrid g(300, 100, 0.1, {0, 0}, Cell::kFree);
  testmaps::fill(g, 100, 0, 102, 100);  // two walls of 0.2 m, 10 m apart
  testmaps::fill(g, 200, 0, 202, 100);
  const SignalWorld w(g, paper_signal_params());
  const Vec2 a{5.05, 5.0}, b{25.05, 5.0};  // 20 m apart, both walls between
  EXPECT_EQ(w.walls(a, b), 2);
  // -38 - 23 log10(20) - 2 * 3.37 = -74.664
  EXPECT_NEAR(w.mean_dbm(a, b), -74.66369, 1e-5);
  EXPECT_TRUE(w.link(a, b));
  NormalSource noise(1);
  commap::test::HeapTripwire wire(commap::test::HeapTripwire::Mode::kFail);
  double s = 0;
  for (int i = 0; i < 100; ++i) s += w.reading(a, b, -1, noise).value_or(0.0);
  EXPECT_EQ(wire.violations(), 0u);
  EXPECT_NEAR(s / 100, -74.66, 0.5);
}

TEST(SignalParamsFile, AllKeys) {
  const auto r = parse_signal_params(R"(
# a comment
[signal]
p_d0_dbm = -40
d0_m = 1.5
path_loss = 2.0
wall_factor_db = 3
max_walls = 4
cutoff_dbm = -95.0
max_dbm = -5.0
range_m = 40
noise_sigma_db = 0.5
tx_offsets_db = [1.0, -2.5]
)", "signal.toml");
  ASSERT_TRUE(r.ok()) << r.error().message;
  const SignalParams& p = r.value();
  EXPECT_EQ(p.p_d0_dbm, -40.0);
  EXPECT_EQ(p.d0_m, 1.5);
  EXPECT_EQ(p.path_loss, 2.0);
  EXPECT_EQ(p.wall_factor_db, 3.0);
  EXPECT_EQ(p.max_walls, 4);
  EXPECT_EQ(p.cutoff_dbm, -95.0);
  EXPECT_EQ(p.max_dbm, -5.0);
  EXPECT_EQ(p.range_m, 40.0);
  EXPECT_EQ(p.noise_sigma_db, 0.5);
  EXPECT_EQ(p.tx_offset_db[0], 1.0);
  EXPECT_EQ(p.tx_offset_db[1], -2.5);
  EXPECT_EQ(p.tx_offset_db[2], 0.0);
}

TEST(SignalParamsFile, PresetFirstThenKeysAndDrawnOffsets) {
  const auto r = parse_signal_params(
      "[signal]\nnoise_sigma_db = 2\npreset = \"20m\"\ntx_offset_sigma_db = 3\ntx_offset_seed = 4\n"
      "tx_offsets_db = [0.5]\n",
      "x.toml");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().path_loss, 4.1);
  EXPECT_EQ(r.value().noise_sigma_db, 2.0);  // not undone by the preset written after it
  SignalParams drawn;
  draw_tx_offsets(drawn, 3.0, 4);
  EXPECT_EQ(r.value().tx_offset_db[0], 0.5);
  EXPECT_EQ(r.value().tx_offset_db[1], drawn.tx_offset_db[1]);
}

void expect_error(std::string_view text, std::string_view needle1, std::string_view needle2 = "") {
  const auto r = parse_signal_params(text, "bad.toml");
  ASSERT_FALSE(r.ok()) << text;
  EXPECT_NE(r.error().message.find("bad.toml"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find(needle1), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find(needle2), std::string::npos) << r.error().message;
}

TEST(SignalParamsFile, BadFilesNameTheKey) {
  expect_error("[signal]\npath_los = 2\n", "bad.toml:2:", "signal.path_los: unknown key");
  expect_error("[signal]\npath_loss = \"high\"\n", "signal.path_loss: must be a number", "high");
  expect_error("[signal]\n\nd0_m = 0\n", "bad.toml:3:", "signal.d0_m");
  expect_error("[signal]\nnoise_sigma_db = -1\n", "signal.noise_sigma_db", "-1");
  expect_error("[signal]\nmax_walls = 2.5\n", "signal.max_walls: must be an integer");
  expect_error("[signal]\ncutoff_dbm = -5\n", "signal.cutoff_dbm", "below signal.max_dbm");
  // Named at its line, given either way round, with the values as given.
  expect_error("[signal]\npath_loss = 2\nmax_dbm = -95\n", "bad.toml:3:", "signal.cutoff_dbm (-93) must be below signal.max_dbm (-95)");
  expect_error("[signal]\ncutoff_dbm = -5\n", "bad.toml:2:", "(-5) must be below");
  // A path-loss exponent of 0 is a signal that never fades.
  expect_error("[signal]\npath_loss = 0\n", "bad.toml:2:", "signal.path_loss: must be a number > 0 and <= 20, got 0");
  expect_error("[signal]\npreset = \"30m\"\n", "signal.preset: must be one of");
  expect_error("[signal]\ntx_offsets_db = [1, \"a\"]\n", "signal.tx_offsets_db[1]");
  expect_error("[signal]\ntx_offsets_db = 3\n", "signal.tx_offsets_db: must be an array");
  expect_error("[signal]\ntx_offset_seed = 3\n", "needs tx_offset_sigma_db");
  expect_error("[signal]\ntx_offset_sigma_db = 31\n", "signal.tx_offset_sigma_db: must be a number >= 0 and <= 30", "31");
  expect_error("[signal]\npath_loss = nan\n", "signal.path_loss");
  expect_error("[signal]\npath_loss = = 2\n", "bad.toml:2:", "not valid TOML");
  expect_error("path_loss = 2\n", "no [signal] table");
  expect_error("signal = 3\n", "must be a table");
}

// Inputs that crash toml++ 3.3 itself (found by tests/fuzz/fuzz_signal_params.cpp) are errors
// with the position where toml++ gave up (common/toml.hpp turns its internal checks into errors
// and refuses all but plain ASCII).
TEST(SignalParamsFile, InputsTheTomlParserDoesNotSurvive) {
  expect_error("[signal]\n[(\n", "bad.toml:2:2", "not valid TOML");
  expect_error("[signal]\n[[=\n", "bad.toml:2:3", "not valid TOML");
  expect_error("[signal]\n# \xef\xbb\x9f\n", "bad.toml:2:3", "byte 0xef not allowed");
  expect_error("[signal]\nx = [}\n", "bad.toml:2:6", "not valid TOML");
  expect_error("[signal]\npath_loss = 2\x01\n", "byte 0x01");
  // Malformed values inside arrays trip toml++'s value scanner (fuzz_signal_params found it).
  expect_error("pah= [0, 1h=[--D-x= 0,, 11,1.=", "bad.toml:1:22", "not valid TOML");
  expect_error("[signal]\ntx_offsets_db = [1, --2]\n", "bad.toml:2:22", "not valid TOML");
  expect_error("[signal]\npath_loss = 2.\n", "bad.toml:2:15", "not valid TOML");
  expect_error("[\rsiW]#\n", "bad.toml:1:2", "byte 0x0d");  // a CR that ends no line
  // The position of an internal check is found however far into the file it trips.
  expect_error("[signal]\npath_loss = 2\n\n# fine so far\n[(\n", "bad.toml:5:2", "not valid TOML");
  // The same guard for a command-line setting (no position: it is not a file).
  const auto r = apply_signal_setting("x=[}", SignalParams{});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message.rfind("--signal x=[}: not valid TOML", 0), 0u) << r.error().message;
}

// toml++ reads all of TOML, so what a hand-written subset refused before is read as TOML says:
// an array over several lines, escapes in strings (then checked like any value).
TEST(SignalParamsFile, FullTomlIsRead) {
  const auto r = parse_signal_params("[signal]\ntx_offsets_db = [1,\n2]\n", "ok.toml");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().tx_offset_db[0], 1.0);
  EXPECT_EQ(r.value().tx_offset_db[1], 2.0);
  expect_error("[signal]\npreset = \"a\\tb\"\n", "bad.toml:2:10", "signal.preset: must be one of");
}

// What parameter files need still parses: comments, dotted headers, signs, exponents, '_'.
TEST(SignalParamsFile, TheAcceptedSubsetCoversParameterFiles) {
  const auto r = parse_signal_params(
      "# a comment\n[signal] # trailing\n  p_d0_dbm = -4_0.0e0  # dBm\nd0_m=+1\n"
      "tx_offsets_db = [ 1.5, -2e0, ]\r\npreset = '20m'\n\n[other.table]\nflag = true\n",
      "ok.toml");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().p_d0_dbm, -40.0);
  EXPECT_EQ(r.value().tx_offset_db[0], 1.5);
  EXPECT_EQ(r.value().tx_offset_db[1], -2.0);
}

TEST(SignalParamsFile, MissingFile) {
  const auto r = load_signal_params("no/such/signal.toml");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("no/such/signal.toml: cannot open"), std::string::npos);
}

TEST(SignalSetting, KeyEqualsValue) {
  auto r = apply_signal_setting("path_loss=4.1", SignalParams{});
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().path_loss, 4.1);
  r = apply_signal_setting("preset=20m", SignalParams{});
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().wall_factor_db, 2.0);
  r = apply_signal_setting("tx_offsets_db=[0, 3]", SignalParams{});
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().tx_offset_db[1], 3.0);

  r = apply_signal_setting("path_loss", SignalParams{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("--signal path_loss: expected key=value"), std::string::npos);
  r = apply_signal_setting("noise_sigma_db=-2", SignalParams{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("--signal noise_sigma_db=-2: signal.noise_sigma_db"), std::string::npos)
      << r.error().message;
  r = apply_signal_setting("wat=1", SignalParams{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("unknown key"), std::string::npos);
  r = apply_signal_setting("a]b=1", SignalParams{});
  ASSERT_FALSE(r.ok());
}

}  // namespace
}  // namespace commap::hal::fake
