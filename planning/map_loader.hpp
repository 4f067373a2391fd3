// Loading and saving maps in the ROS map_server format: a YAML file (image, resolution, origin,
// negate, occupied_thresh, free_thresh, mode) next to a PGM or PNG image. Every bad input comes
// back as an Error naming the file and the field; nothing here throws or crashes.
#pragma once

#include <string>
#include <string_view>

#include "common/vec2.hpp"
#include "planning/map_image.hpp"
#include "planning/occupancy_grid.hpp"
#include "common/result.hpp"

namespace commap::planning {

enum class MapMode { kTrinary, kScale, kRaw };

// The YAML's fields, checked.
struct MapInfo {
  std::string image;         // as written in the YAML
  std::string image_path;    // resolved against the YAML's folder (unless absolute)
  double resolution = 0.1;   // metres per pixel, > 0
  Vec2 origin{};             // map-frame position of the lower-left pixel's corner
  double origin_yaw = 0.0;   // kept but not applied: like ROS's costmaps, the grid is axis-aligned
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  MapMode mode = MapMode::kTrinary;
};

struct LoadedMap {
  MapInfo info;
  OccupancyGrid grid;
};

// Parses the YAML text; `yaml_path` names it in errors and is the base of a relative image path.
Result<MapInfo> parse_map_yaml(std::string_view yaml_text, std::string_view yaml_path);

// Classifies every pixel as map_server does: average the channels (in trinary mode the alpha
// channel is averaged in too, as map_server does; in scale mode it is not, and a fully
// transparent pixel is unknown), invert if negate, occ = (255 - value) / 255; occ >
// occupied_thresh is occupied, occ < free_thresh is free, anything between is unknown. In raw
// mode the averaged value v (0..255) is a ROS occupancy value: 0..100 percent thresholded the
// same way, anything above 100 (255 is ROS's -1) unknown. Image row j becomes map row
// height - 1 - j.
OccupancyGrid grid_from_image(const RasterImage& image, const MapInfo& info);

// Reads the YAML and its image.
Result<LoadedMap> load_map(const std::string& yaml_path, ImageLimits limits = {});

// Writes `yaml_path` and, next to it, an image of the same stem with extension .pgm (P5, 8 bit:
// free 254, occupied 0, unknown 205, as map_saver writes), in trinary mode with the usual
// thresholds 0.65 and 0.196; load_map reads back the same grid.
Status save_map(const OccupancyGrid& grid, const std::string& yaml_path);

// The bytes of that PGM and the text of that YAML, for callers that write elsewhere.
std::vector<std::uint8_t> encode_pgm(const OccupancyGrid& grid);
std::string map_yaml_text(const OccupancyGrid& grid, std::string_view image_name);

}  // namespace commap::planning
