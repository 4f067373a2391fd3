// Test helper: the seed's MILP (5)-(12) for the min-max path assignment (seed 000, section IV B)
// written out as a GNU MathProg model with its data, and solved with glpsol (glpk-utils) in a
// temporary folder, as an independent check of planning/minmax_assignment's optimum.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>

namespace commap::planning::test {

// The model for a distance matrix in MinMaxAssigner's layout (row-major (k + n_w)^2, the starts
// 0 .. k-1 first, then the waypoints). After solving it prints "OBJECTIVE <b>".
std::string seed_milp_mathprog(std::span<const double> distance, std::size_t followers, std::size_t waypoints);

// Whether glpsol can be run (found on PATH).
bool glpsol_available();

struct GlpsolOutcome {
  std::optional<double> objective;  // set when glpsol reported an integer optimum
  std::string log;                  // glpsol's output (for failure messages)
};

// Writes model into a fresh temporary folder, runs glpsol on it (time limit in seconds), parses
// the objective, removes the folder.
GlpsolOutcome solve_with_glpsol(const std::string& model, int time_limit_s);

}  // namespace commap::planning::test
