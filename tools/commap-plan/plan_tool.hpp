// commap-plan's work: the settings, running the roadmap-graph pipeline (planning/roadmap_plan.hpp)
// on a map or a roadmap file, the plan as JSON, and the counts printed. main.cpp parses the flags.
#pragma once

#include <string>
#include <vector>

#include "common/vec2.hpp"
#include "planning/roadmap_plan.hpp"

namespace commap::plan_tool {

struct Settings {
  std::string env = "office";   // environment name or map .yaml (unless --roadmap)
  std::string roadmap;          // a roadmap file (planning/README.md, "Roadmap files")
  int robots = 2;
  double cell_m = 16.0;         // the decomposition's squares (maps only)
  double range_m = 50.0;        // R_c for R, when the roadmap file has no links
  int cap = -1;                 // -1: the seed's
  bool greedy = false;          // 2 robots: the greedy instead of the open-path TSP
  std::size_t exact_max = 16;   // Held-Karp up to this many links
  std::uint64_t work = 100000000;
  std::vector<Vec2> starts;     // --start x,y per robot
  std::string out;              // the plan's JSON
  std::string roadmap_out;      // G1 and R as a roadmap file
};

// The plan as JSON (tools/README.md, "commap-plan").
std::string plan_json(const planning::RoadmapPlan& plan, const Settings& s);

// Runs it: prints the counts, writes the outputs; returns the exit code.
int run(const Settings& s);

}  // namespace commap::plan_tool
