// Tests of the command-line signal settings (hal/fake/signal_settings.hpp): presets, the seed's
// keys, the realistic preset's keys and the order they apply in, and the errors.
#include <gtest/gtest.h>

#include <string>
#include <vector>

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
