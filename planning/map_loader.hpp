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
// Refuses a field given twice, a resolution outside 1 mm..10 m and an origin beyond +-1e5 m.
Result<MapInfo> parse_map_yaml(std::string_view yaml_text, std::string_view yaml_path);

// Classifies every pixel as map_server does: average the channels (a grey sample counts as
// three equal colours; in trinary mode the alpha channel is averaged in too, as map_server does,
// so grey+alpha gives (3 g + a) / 4; in scale and raw modes alpha does not count at all, so a
// fully transparent white pixel is free: map_server only uses alpha to keep pixels between the
// thresholds unknown, which this grid does anyway), invert if negate, occ = (255 - value) / 255; occ >
// occupied_thresh is occupied, occ < free_thresh is free, anything between is unknown. In raw
// mode the averaged value v (0..255) is a ROS occupancy value: 0..100 percent thresholded the
// same way, anything above 100 (255 is ROS's -1) unknown. Image row j becomes map row
// height - 1 - j.
OccupancyGrid grid_from_image(const RasterImage& image, const MapInfo& info);

// The largest files load_map reads: a YAML of 1 MB, an image of 256 MB (an 8-bit plain PGM of
// the 2^26 pixels ImageLimits allows); /dev/zero or a directory is an error naming the file, not an allocation.
inline constexpr std::size_t kMaxMapYamlBytes = std::size_t{1} << 20;
inline constexpr std::size_t kMaxMapImageBytes = std::size_t{256} << 20;

// Reads the YAML and its image. Besides the fields, the map is bounded to what a building can
// be: resolution 1 mm to 10 m per pixel, the origin and the far corner within +-1e5 m
// (common/physical_limits.hpp), and no field given twice.
Result<LoadedMap> load_map(const std::string& yaml_path, ImageLimits limits = {});

// Writes `yaml_path` and, next to it, an image of the same stem with extension .pgm (P5, 8 bit:
// free 254, occupied 0, unknown 205, as map_saver writes), in trinary mode with the usual
// thresholds 0.65 and 0.196; load_map reads back the same grid.
Status save_map(const OccupancyGrid& grid, const std::string& yaml_path);

// The bytes of that PGM and the text of that YAML, for callers that write elsewhere.
std::vector<std::uint8_t> encode_pgm(const OccupancyGrid& grid);
std::string map_yaml_text(const OccupancyGrid& grid, std::string_view image_name);

}  // namespace commap::planning
