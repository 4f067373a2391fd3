// The environments shipped with commap, made by the project: "office" (rooms off corridors) and
// "cluttered" (many small obstacles in the open), 80 m x 30 m at 0.1 m, from deterministic
// generators whose output is committed in planning/envs/ (ROS map_server format); and `--env`
// name resolution (office, cluttered, willow, grass, or any path ending in .yaml).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "planning/map_loader.hpp"
#include "planning/occupancy_grid.hpp"
#include "common/result.hpp"

namespace commap::planning {

// The generators: same grid on every run, every machine and standard library (they use their own
// integer random generator and only exactly rounded arithmetic).
OccupancyGrid generate_office();
OccupancyGrid generate_cluttered();

// The names --env accepts besides paths.
inline constexpr const char* kEnvironmentNames = "office, cluttered, willow, grass";
// "office" and "cluttered" (the generated ones); nullptr-free list.
const std::vector<std::string>& generated_environment_names();
// The generator of a generated environment; false if `name` is not one.
bool generate_environment(std::string_view name, OccupancyGrid& out);

// Where planning/envs is: $COMMAP_ENV_DIR, then <directory of this executable>/../planning/envs,
// then ./planning/envs (the first that holds office.yaml). The error lists where it looked.
Result<std::string> find_env_dir();

// The YAML path of an environment: a name above, or anything ending in .yaml (returned as is).
// willow and grass are the real maps of ../shared/maps (looked for in $COMMAP_SHARED_MAPS, then
// next to the project: <project>/../shared/maps, then ./../shared/maps).
Result<std::string> resolve_environment(std::string_view name_or_path);

// resolve_environment, then load_map.
Result<LoadedMap> load_environment(std::string_view name_or_path);

}  // namespace commap::planning
