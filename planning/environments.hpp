// `--env` name resolution: the environments shipped in planning/envs/ (ROS map_server format;
// made by the generators of hal/fake/env_generators.hpp), the real maps of ../shared/maps, or
// any path ending in .yaml.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "planning/map_loader.hpp"
#include "planning/occupancy_grid.hpp"
#include "common/result.hpp"

namespace commap::planning {

// The names --env accepts besides paths.
inline constexpr const char* kEnvironmentNames = "office, cluttered, willow, grass";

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
