// commap-sim's world: the map and its free space, the signal model over it (the link model of
// the simulated radio and the truth the merged map is scored against), where the robots start,
// and the test pairs of the metrics. Built once at start; read-only afterwards.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/pose.hpp"
#include "common/result.hpp"
#include "estimation/types.hpp"
#include "hal/fake/signal_model.hpp"
#include "hal/fake/signal_settings.hpp"
#include "planning/free_space.hpp"
#include "planning/map_loader.hpp"

namespace commap::sim {

struct WorldSettings {
  std::string env = "office";                // a name of planning/environments.hpp or a .yaml
  std::string signal_file;                   // TOML [signal] table, or empty
  std::vector<std::string> signal_settings;  // preset names or key=value, applied in order
  int robots = 4;
  std::uint64_t seed = 1;
  int test_pairs = 10000;
  double start_spacing_m = 1.0;
};

// One test pair of the metrics, with the noiseless truth there.
struct TestPair {
  estimation::LocationPair pair;
  double truth_dbm = 0.0;  // the model's mean: no noise, no transmit offset, walls on the grid
};

class SimWorld {
 public:
  // Loads and checks everything; on bad input prints the reason (naming the input) and returns
  // null with the exit code in *exit_code: 2 for a bad argument (unknown environment, bad
  // --signal), 1 for a bad or missing file or a map the team does not fit in. `program` starts
  // every message: commap-sitl loads its world here too, and its users saw "commap-sim: ...".
  static std::unique_ptr<SimWorld> load(const WorldSettings& s, int* exit_code, const char* program = "commap-sim");
  // Over a grid already in memory (tests), or an Error naming what does not fit.
  static Result<std::unique_ptr<SimWorld>> create(planning::LoadedMap map, const hal::fake::TrueSignalSettings& signal,
                                                  const WorldSettings& s);
  // The seed's model with these parameters.
  static Result<std::unique_ptr<SimWorld>> create(planning::LoadedMap map, const hal::fake::SignalParams& params,
                                                  const WorldSettings& s) {
    return create(std::move(map), hal::fake::TrueSignalSettings{params, std::nullopt}, s);
  }
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;

  const std::string& name() const { return name_; }
  const std::string& yaml() const { return yaml_; }
  const planning::LoadedMap& map() const { return map_; }
  const planning::OccupancyGrid& grid() const { return map_.grid; }
  const planning::FreeSpace& free_space() const { return *free_space_; }
  // The true signal: the seed's model (the default) or the realistic test signal.
  const hal::fake::TrueSignal& signal() const { return *signal_; }
  bool realistic() const { return realistic_; }
  const hal::fake::SignalParams& params() const { return signal_->params(); }
  double range_m() const { return signal_->params().range_m; }

  // Where robot i starts (map frame, facing +x), and the free component they all stand in.
  const std::vector<Pose2>& starts() const { return starts_; }
  int team_component() const { return component_; }
  const std::vector<TestPair>& test_pairs() const { return test_pairs_; }
  // Walls between a and b on the grid, as readings and test pairs count them.
  std::uint16_t walls(Vec2 a, Vec2 b) const;
  // The map's extent: xmin, ymin, xmax, ymax.
  std::array<double, 4> bounds() const;

 private:
  SimWorld() = default;
  Status build(const WorldSettings& s);

  std::string name_, yaml_;
  planning::LoadedMap map_;
  std::unique_ptr<planning::FreeSpace> free_space_;
  std::unique_ptr<hal::fake::TrueSignal> signal_;
  bool realistic_ = false;
  std::vector<Pose2> starts_;
  int component_ = -1;
  std::vector<TestPair> test_pairs_;
};

// The robots' start poses: `robots` points of a `spacing` lattice anchored at the free cell of
// the largest component nearest the map's lower-left corner, taken nearest first, all in that
// component with 0.3 m of clearance beyond the footprint (room to turn on the spot). Fewer than `robots` when the component is too small.
std::vector<Pose2> start_poses(const planning::FreeSpace& fs, int robots, double spacing_m, int* component);

// `count` pairs of free locations of component `component`, at most `range_m` apart, each with
// its wall count and noiseless truth; drawn with their own generator from `seed`. Fewer when
// the draws run out (a component too small for pairs that far apart never gives up otherwise).
// Wall counts are the map's (the grid the robots are given), as the readings' are.
std::vector<TestPair> draw_test_pairs(const hal::fake::TrueSignal& signal, const planning::OccupancyGrid& grid,
                                      const planning::FreeSpace& fs, int component, int count, std::uint64_t seed);

// Seeds of the simulation's independent random streams, derived from the run's seed.
enum class Stream : std::uint64_t { kTestPairs = 1, kLinkNoise, kMedium, kPoseNoise, kMission, kEmulator };
std::uint64_t stream_seed(std::uint64_t seed, Stream s, int robot = 0);

}  // namespace commap::sim
