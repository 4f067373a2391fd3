// commap-world generate: writes a generated environment in ROS map_server format (how the files
// in planning/envs/ were made).
#include <cstdio>

#include "hal/fake/env_generators.hpp"
#include "planning/environments.hpp"
#include "planning/map_loader.hpp"
#include "tools/commap-world/world.hpp"
#include "tools/lib/cli.hpp"

namespace commap::world {

int run_generate(const std::string& env, const std::string& out) {
  planning::OccupancyGrid g;
  if (!hal::fake::generate_environment(env, g)) {
    std::fprintf(stderr, "commap-world: generate: '%s' is not a generated environment (office, cluttered)\n",
                 env.c_str());
    return tools::kExitUsage;
  }
  // The YAML names its raster (the same name ending in .pgm): anything but a .yaml name could
  // be that raster itself, and the YAML would overwrite it.
  if (out.size() <= 5 || out.compare(out.size() - 5, 5, ".yaml") != 0) {
    std::fprintf(stderr, "commap-world: generate: -o %s: must end in .yaml (the map YAML; its .pgm is written beside it)\n",
                 out.c_str());
    return tools::kExitUsage;
  }
  if (auto s = planning::save_map(g, out); !s.ok()) {  // atomic: a failed write leaves the old files
    std::fprintf(stderr, "commap-world: %s\n", s.error().message.c_str());
    return tools::kExitBadInput;
  }
  std::printf("wrote %s and its .pgm (%d x %d cells at %g m)\n", out.c_str(), g.width(), g.height(), g.resolution());
  return 0;
}

}  // namespace commap::world
