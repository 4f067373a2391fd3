// An experiment grid (the seed's section IV, the small test grid, or a TOML file) and the
// missions it expands to: every env x robots x strategy x seed, plus the robustness rows (one
// setting changed from a base cell: loss, a kill, a signal preset, the map).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "common/result.hpp"

namespace commap::experiment {

struct RobustnessRow {
  std::string name;                // e.g. "loss 10 %"
  std::string env;                 // empty: the base cell's
  std::vector<std::string> flags;  // commap-sim flags added to the base cell's, e.g. --loss 0.1
};

struct Grid {
  std::string name;
  double minutes = 30.0;
  std::vector<std::uint64_t> seeds;
  std::vector<std::string> envs;
  std::vector<int> robots;
  std::vector<std::string> strategies;                            // any name: commap-sim judges it
  std::vector<std::string> flags;                                 // added to every mission
  std::map<std::string, std::vector<std::string>> strategy_flags;  // added to that strategy's missions
  // The robustness rows vary one setting of the base cell (env, robots, strategy), each over
  // every seed; the base cell itself is the row "baseline".
  bool robustness = false;
  std::string base_env;
  int base_robots = 0;
  std::string base_strategy;
  std::vector<RobustnessRow> rows;
};

// One commap-sim mission.
struct Job {
  std::string name;  // its folder under runs/, e.g. office-r4-pm-s1 or office-r4-pm-loss0.1-s1
  std::string env;
  int robots = 0;
  std::string strategy;
  std::uint64_t seed = 0;
  double minutes = 0.0;
  std::vector<std::string> variant;  // the robustness flags (none for a grid cell)
  std::vector<std::string> rows;     // the robustness rows it belongs to ("baseline", "loss 10 %")
  bool in_grid = false;              // a cell of the env x robots x strategy grid
};

// The built-in grids: "seed" (Office and Cluttered x 2, 4, 6 robots x PM, RM, RAND x 5 runs x
// 30 minutes with the seed's constant-mean GPs, and the robustness rows at 4 robots with PM in
// the Office, one of them commap's map-aware mean) and "small" (2 robots
// x PM, RAND x 2 seeds x 5 minutes in the Office). Anything else is an error naming the choices, of kind
// kUsage (exit 2: the name is an argument).
Result<Grid> builtin_grid(const std::string& name);
// A grid from a TOML file (format in tools/README.md, "commap-experiment"); errors name the
// file, the key and what is wrong.
Result<Grid> grid_from_toml(const std::string& path);
// seed, small, or a path ending in .toml.
Result<Grid> load_grid(const std::string& grid);

// Every mission of the grid, each once (a robustness row that equals a grid cell, such as the
// baseline or the map row, shares its missions). Different missions that would get one folder
// name are not merged: an Error names the folder and the first two missions that clash.
Result<std::vector<Job>> expand(const Grid& grid);

// The option a word of a flag list names: "--mean" for "--mean" and "--mean=map", "" for a
// value ("constant", "-1").
std::string option_name(const std::string& w);

// The grid's flags for a mission with these variant flags: a flag the variant sets (a word
// starting with "--", also as --name=value, with the words after it up to the next such word) is dropped from the
// grid's, so a row can change a setting every mission has (--mean map over --mean constant)
// instead of giving commap-sim the flag twice.
std::vector<std::string> flags_without(const std::vector<std::string>& grid_flags, const std::vector<std::string>& variant);

// A mission's flags for its strategy and variant (plan's order: the strategy's flags, then the
// grid's): a variant's flag replaces the strategy's and the grid's of that name, a strategy's
// flag the grid's.
std::vector<std::string> strategy_flags_of(const Grid& grid, const std::string& strategy, const std::vector<std::string>& variant);
std::vector<std::string> grid_flags_of(const Grid& grid, const std::string& strategy, const std::vector<std::string>& variant);

// A variant's part of a folder name: the flags without dashes, joined by '-', anything other
// than [A-Za-z0-9._@=] turned into '_' (--loss 0.1 --kill 1@10 -> loss0.1-kill1@10).
std::string variant_tag(const std::vector<std::string>& flags);

}  // namespace commap::experiment
