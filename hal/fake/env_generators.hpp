// Generators of the shipped environments "office" and "cluttered" (80 m x 30 m at 0.1 m), whose
// output is committed in planning/envs/: part of the simulated world, like the signal model.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "planning/occupancy_grid.hpp"

namespace commap::hal::fake {

// The generators: same grid on every run, every machine and standard library (they use their own
// integer random generator and only exactly rounded arithmetic).
planning::OccupancyGrid generate_office();
planning::OccupancyGrid generate_cluttered();

// "office" and "cluttered" (the generated ones); nullptr-free list.
const std::vector<std::string>& generated_environment_names();
// The generator of a generated environment; false if `name` is not one.
bool generate_environment(std::string_view name, planning::OccupancyGrid& out);

}  // namespace commap::hal::fake
