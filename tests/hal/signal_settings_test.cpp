// Tests of the command-line signal settings (hal/fake/signal_settings.hpp): presets, the seed's
// keys, the realistic preset's keys and the order they apply in, and the errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "hal/fake/signal_params.hpp"
#include "hal/fake/signal_settings.hpp"
#include "planning/occupancy_grid.hpp"

namespace commap::hal::fake {
namespace {

Result<TrueSignalSettings> apply(std::vector<std::string> settings) {
  TrueSignalSettings s;
  const Status st = apply_signal_settings(settings, s);
  if (!st.ok()) return st.error();
  return s;
}

TEST(SignalSettings, NoSettingsIsTheSeedsModelWithThePapersParameters) {
  const auto s = apply({});
  ASSERT_TRUE(s.ok());
  EXPECT_FALSE(s.value().realistic);
  EXPECT_EQ(s.value().params.range_m, paper_signal_params().range_m);
}

TEST(SignalSettings, RealisticPresetThenItsKeysAndTheSeedsKeysInOrder) {
  const auto s = apply({"realistic", "shadow_sd_db=6", "noise_sigma_db=3", "missing_obstacles=5"});
  ASSERT_TRUE(s.ok()) << s.error().message;
  ASSERT_TRUE(s.value().realistic);
  EXPECT_EQ(s.value().realistic->shadow_sd_db, 6.0);
  EXPECT_EQ(s.value().realistic->missing_obstacles, 5);
  // The seed's keys refine the realistic model's base.
  EXPECT_EQ(s.value().realistic->base.noise_sigma_db, 3.0);
  EXPECT_EQ(s.value().params.noise_sigma_db, 3.0);
}

TEST(SignalSettings, ALaterPresetReplacesTheRealisticOne) {
  const auto s = apply({"realistic", "20m"});
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_FALSE(s.value().realistic);
  EXPECT_EQ(s.value().params.range_m, range20_signal_params().range_m);
  const auto q = apply({"preset=realistic"});
  ASSERT_TRUE(q.ok());
  EXPECT_TRUE(q.value().realistic);
}

TEST(SignalSettings, ErrorsNameTheSettingAndWhatIsWrong) {
  const auto before = apply({"shadow_sd_db=6"});
  ASSERT_FALSE(before.ok());
  EXPECT_NE(before.error().message.find("--signal shadow_sd_db=6"), std::string::npos) << before.error().message;
  EXPECT_NE(before.error().message.find("give --signal realistic first"), std::string::npos);
  const auto bad_preset = apply({"Realistic"});
  ASSERT_FALSE(bad_preset.ok());
  EXPECT_NE(bad_preset.error().message.find("must be one of paper (= 50m), 20m, realistic"), std::string::npos)
      << bad_preset.error().message;
  for (const char* bad : {"realistic_seed=nan", "shadow_sd_db=1e308", "shadow_sd_db=-1"}) {
    const auto r = apply({"realistic", bad});
    EXPECT_FALSE(r.ok()) << bad;
  }
  EXPECT_FALSE(apply({"noise_sigma_db=oops"}).ok());
  EXPECT_FALSE(apply({"=3"}).ok());
}

// Careless-user review, round 7: each --signal was checked alone, so tx_offset_seed (which
// needs tx_offset_sigma_db) could not be given at all, and max_dbm then cutoff_dbm failed where
// cutoff_dbm then max_dbm passed. The seed's keys are now one table, as a file's [signal].
TEST(SignalSettings, TheSeedsKeysAreCheckedTogetherWhateverTheirOrder) {
  const auto file = parse_signal_params("[signal]\ntx_offset_sigma_db = 2\ntx_offset_seed = 7\n", "f.toml", paper_signal_params());
  ASSERT_TRUE(file.ok()) << file.error().message;
  for (const auto& order : {std::vector<std::string>{"tx_offset_sigma_db=2", "tx_offset_seed=7"},
                            std::vector<std::string>{"tx_offset_seed=7", "tx_offset_sigma_db=2"}}) {
    const auto s = apply(order);
    ASSERT_TRUE(s.ok()) << order[0] << ": " << s.error().message;
    EXPECT_EQ(s.value().params.tx_offset_db, file.value().tx_offset_db) << order[0];
  }
  const auto seven = apply({"tx_offset_sigma_db=2", "tx_offset_seed=7"}), one = apply({"tx_offset_sigma_db=2"});
  ASSERT_TRUE(one.ok());
  EXPECT_NE(seven.value().params.tx_offset_db, one.value().params.tx_offset_db) << "the seed was not used";
  // Both orders of a cutoff and a maximum below the defaults' (-93, -10) give one result.
  const auto a = apply({"max_dbm=-100", "cutoff_dbm=-110"}), b = apply({"cutoff_dbm=-110", "max_dbm=-100"});
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(b.ok()) << b.error().message;
  EXPECT_EQ(a.value().params.cutoff_dbm, -110.0);
  EXPECT_EQ(a.value().params.max_dbm, -100.0);
  EXPECT_EQ(b.value().params.cutoff_dbm, -110.0);
  EXPECT_EQ(b.value().params.max_dbm, -100.0);
  // And over the realistic preset's base, with its own keys between.
  const auto r = apply({"realistic", "max_dbm=-100", "shadow_sd_db=6", "cutoff_dbm=-110"});
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().realistic->base.max_dbm, -100.0);
  // A key given again takes its last value, as before.
  const auto again = apply({"path_loss=3", "path_loss=2.5"});
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again.value().params.path_loss, 2.5);
}

TEST(SignalSettings, ErrorsOfKeysCheckedTogetherNameTheSettingAtFault) {
  // Each value's own range still names its setting, wherever it is in the list.
  auto r = apply({"cutoff_dbm=-110", "path_loss=-1", "max_dbm=-100"});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message.rfind("--signal path_loss=-1: signal.path_loss: must be a number > 0", 0), 0u) << r.error().message;
  // An impossible pair names the setting that made it.
  r = apply({"path_loss=3", "cutoff_dbm=-5"});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "--signal cutoff_dbm=-5: signal.cutoff_dbm (-5) must be below signal.max_dbm (-10)");
  r = apply({"path_loss=3", "tx_offset_seed=3"});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "--signal tx_offset_seed=3: signal.tx_offset_seed: needs tx_offset_sigma_db");
  r = apply({"tx_offset_seed=-3", "tx_offset_sigma_db=2"});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("--signal tx_offset_seed=-3: signal.tx_offset_seed: must be an integer >= 0"), std::string::npos)
      << r.error().message;
  r = apply({"tx_offset_sigma_db=99"});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("--signal tx_offset_sigma_db=99: signal.tx_offset_sigma_db: must be a number"), std::string::npos)
      << r.error().message;
}

// Careless-user review, round 7: --signal path_loss was read as a preset's name ("signal.preset:
// must be one of ...").
TEST(SignalSettings, AKeyWithoutItsValueSaysToGiveOne) {
  for (const std::string key : {"path_loss", "cutoff_dbm", "shadow_sd_db"}) {
    const auto r = apply({key});
    ASSERT_FALSE(r.ok()) << key;
    EXPECT_EQ(r.error().message, "--signal " + key + ": " + key + " is a setting, give " + key +
                                     "=VALUE (presets are names: paper (= 50m), 20m, realistic)");
  }
  EXPECT_TRUE(apply({"paper"}).ok());
}

// Careless-user review, round 7: a signal file no robot could hear under was blamed on --signal.
TEST(SignalParams, AnInaudibleFileIsNamedAtItsLineWhenAsked) {
  char path[] = "/tmp/commap-signal-XXXXXX";
  const int fd = ::mkstemp(path);
  ASSERT_GE(fd, 0);
  const std::string text = "# a file\n[signal]\npath_loss = 2\ncutoff_dbm = -20\n";
  ASSERT_EQ(::write(fd, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  ::close(fd);
  EXPECT_TRUE(load_signal_params(path, paper_signal_params()).ok()) << "not asked: loads";
  const auto r = load_signal_params(path, paper_signal_params(), true);
  ::unlink(path);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message.rfind(std::string(path) + ":4:", 0), 0u) << r.error().message;  // cutoff_dbm's line
  EXPECT_NE(r.error().message.find(": p_d0_dbm -38 dBm (the signal at d0_m = 1 m) is not above cutoff_dbm -20 dBm"), std::string::npos)
      << r.error().message;
}

TEST(SignalSettings, MakeTrueSignalGivesTheChosenModel) {
  const planning::OccupancyGrid grid(40, 40, 0.5, {0.0, 0.0}, planning::Cell::kFree);
  TrueSignalSettings seed;
  const auto a = make_true_signal(grid, seed);
  EXPECT_NE(dynamic_cast<const SeedSignal*>(a.get()), nullptr);
  const auto r = apply({"realistic"});
  ASSERT_TRUE(r.ok());
  const auto b = make_true_signal(grid, r.value());
  const auto* real = dynamic_cast<const RealisticSignal*>(b.get());
  ASSERT_NE(real, nullptr);
  EXPECT_EQ(real->realistic().shadow_sd_db, RealisticParams{}.shadow_sd_db);
}

}  // namespace
}  // namespace commap::hal::fake
