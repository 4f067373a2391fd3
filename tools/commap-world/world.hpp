// commap-world: the pieces its subcommands share (the loaded environment, the signal parameters,
// pair sampling). See tools/README.md for the commands.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "common/rng.hpp"
#include "common/vec2.hpp"
#include "planning/free_space.hpp"
#include "planning/map_loader.hpp"
#include "hal/fake/realistic_signal.hpp"
#include "hal/fake/signal_model.hpp"
#include "hal/fake/true_signal.hpp"

namespace commap::world {

struct Common {
  std::string env = "office";
  std::string signal_file;                // --signal-file
  std::vector<std::string> signal_settings;  // --signal key=value, in order
  std::uint64_t seed = 1;
};

struct World {
  std::string name;  // as given to --env
  std::string yaml;  // the file it resolved to
  planning::LoadedMap map;
  hal::fake::SignalParams params;
  // Set by --signal realistic (or preset=realistic): the realistic model, whose base is `params`.
  std::optional<hal::fake::RealisticParams> realistic;
};

// The world's true signal: the seed's model, or the realistic one when chosen. The seed's model
// holds a reference to w.map.grid (w must outlive it); the realistic one copies the grid.
std::unique_ptr<hal::fake::TrueSignal> make_signal(const World& w);

// Loads the environment and the signal parameters, or an Error naming the input (printed after
// "commap-world: "): Kind::kUsage for a bad argument (an unknown environment name, a bad
// --signal key=value), else for a bad or missing file.
Result<World> load_world(const Common& c);

// Refuses (printing why, true) an output that is one of the world's input files: the map YAML,
// its image or the signal file.
bool output_is_an_input(const World& w, const Common& c, const std::string& out);

// A pair of free locations at most `range` apart, both in the largest free component; nullopt if
// none was found in a bounded number of draws.
std::optional<std::pair<Vec2, Vec2>> sample_pair(const planning::FreeSpace& fs, double range, SplitMix64& rng);

int run_info(const Common& c, int pairs);
int run_render(const Common& c, const std::string& source, int tx_robot, int scale, const std::string& out);
// What sample writes besides the readings: nothing, a truth_dbm column (the noiseless mean the
// reading scattered around), or only test pairs with their truth (no readings, none skipped).
enum class SampleTruth { kNone, kColumn, kPairsOnly };
// walls: a last column `walls`, the wall count of the map the robots are given
// (planning::grid_wall_count, what the map-aware mean sees), for models fitted outside commap.
// censored_out (may be empty): also write the silent pairs as censored readings (rssi_dbm = the cutoff).
int run_sample(const Common& c, int readings, int robots, SampleTruth truth, bool walls, const std::string& out,
               const std::string& censored_out = "");
int run_generate(const std::string& env, const std::string& out);

}  // namespace commap::world
