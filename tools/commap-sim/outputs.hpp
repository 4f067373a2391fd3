// commap-sim's outputs in --out: metrics.csv (deterministic: the same seed gives the same bytes),
// summary.json (settings, final metrics, per-robot figures, counters, the wall times), map.cmap
// (the merged map with its readings), metrics.png and map.png. Every file is written atomically
// (common/file_io.hpp): a failed run leaves the old file or none, never half of one.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/vec2.hpp"
#include "firmware/node.hpp"
#include "hal/fake/radio_medium.hpp"
#include "tools/commap-sim/metrics.hpp"
#include "tools/commap-sim/options.hpp"
#include "tools/commap-sim/sim_world.hpp"
#include "tools/lib/render.hpp"

namespace commap::sim {

inline constexpr const char* kMetricsHeader = "t_s,rmse_db,mean_std_db,cover95,readings,distance_m,fit_s,rmse_link_db,brier";

struct RobotSummary {
  int id = 0;
  std::string role, mode;
  double distance_m = 0.0;
  std::size_t readings = 0;          // held at the end (Node::readings())
  bool killed = false;
  double killed_at_min = 0.0;
  firmware::NodeCounters counters;
  firmware::TimeSplit time;          // where its mission time went
  std::uint64_t jobs = 0;
  double jobs_modelled_s = 0.0;      // virtual time charged for its jobs
  double jobs_wall_s = 0.0;          // what they took on this machine
  // Time its true pose spent outside the free space (the footprint on an obstacle: the emulator
  // does not simulate contact, so this says how often a mission drove into walls).
  double off_free_space_s = 0.0;
};

struct RunSummary {
  SimOptions options;
  std::string env_yaml;
  double mission_s = 0.0;            // simulated seconds
  double wall_s = 0.0;               // the whole run, measured
  Evaluation final_eval;
  std::size_t final_readings = 0;    // in the merged map
  double mean_distance_m = 0.0;
  std::uint32_t team_fits = 0;
  double team_fit_wall_s = 0.0;      // all refits of the merged map, measured
  double last_fit_wall_s = 0.0;
  std::uint64_t jobs = 0;
  std::uint64_t steps = 0;
  hal::fake::MediumCounters medium;
  std::vector<RobotSummary> robots;
};

// metrics.csv's text: the header and one line per row, fixed decimals.
std::string format_metrics_csv(std::span<const MetricsRow> rows);
// trajectories.csv's text: t_s,robot,x,y,yaw, one row per robot per point (point k at k times
// period_s of mission time), ordered by time then robot; the true poses, what commap-bag
// export replays (ros/README.md).
inline constexpr const char* kTrajectoriesHeader = "t_s,robot,x,y,yaw";
std::string format_trajectories_csv(const std::vector<std::vector<Vec2>>& points,
                                    const std::vector<std::vector<double>>& headings, double period_s);
// summary.json's text (one object, pretty-printed, ends with a newline).
std::string format_summary_json(const RunSummary& s);
// A JSON string literal of s (quotes and escapes).
std::string json_string(const std::string& s);

// Each returns an Error naming the file when it cannot be written. (Text files: common/file_io.hpp's
// write_text.)
Status write_metrics_png(const std::string& path, std::span<const MetricsRow> rows);
// The merged map's predicted mean from `source` to every free cell, with each robot's
// trajectory (true poses) in its own colour and its start marked.
Status write_map_png(const std::string& path, const SimWorld& world, const estimation::CommMap& map,
                     Vec2 source, std::span<const std::vector<Vec2>> trajectories);

// The map alone with each robot's trajectory (commap-sitl when no leader wrote a map: RAND).
Status write_trajectories_png(const std::string& path, const SimWorld& world,
                              std::span<const std::vector<Vec2>> trajectories);

// The colour of robot i's trajectory.
tools::Rgb robot_colour(int i);

}  // namespace commap::sim
