// ROS map_server YAML + image loading and saving (see map_loader.hpp). yaml-cpp throws on bad
// input; every exception is caught here and becomes an Error naming the file and the field.
#include "planning/map_loader.hpp"

#include <yaml-cpp/yaml.h>

#include <set>

#include "common/file_io.hpp"
#include "common/physical_limits.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>

namespace commap::planning {
namespace {

std::string fmt(double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

Error field_error(std::string_view file, const char* field, const std::string& what) {
  return Error{std::string(file) + ": field '" + field + "': " + what};
}

// The scalar text of a node, for messages ("got 'abc'").
std::string shown(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "nothing";
}

Result<double> number_field(const YAML::Node& root, std::string_view file, const char* field) {
  const YAML::Node n = root[field];
  if (!n.IsDefined() || n.IsNull()) return field_error(file, field, "missing");
  double v = 0.0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
    return field_error(file, field, "expected a finite number, got " + shown(n));
  }
  return v;
}

// A size in metres for messages, without an exponent ("100000 m").
std::string metres(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed);
  return std::string(buf, r.ptr) + " m";
}

}  // namespace

Result<MapInfo> parse_map_yaml(std::string_view yaml_text, std::string_view yaml_path) {
  const std::string file(yaml_path);
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::ParserException& e) {
    return Error{file + ": bad YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                 std::to_string(e.mark.column + 1) + ": " + e.msg};
  } catch (const std::exception& e) {
    return Error{file + ": bad YAML: " + e.what()};
  }
  if (!root.IsMap()) return Error{file + ": expected a YAML mapping with the map_server fields (image, resolution, ...)"};

  try {
    // yaml-cpp keeps every pair of a mapping but answers root["image"] with the first: a second
    // `image:` or `resolution:` would be ignored without a word, so it is refused.
    std::set<std::string> seen;
    for (auto it = root.begin(); it != root.end(); ++it) {
      const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string();
      if (!seen.insert(key).second) {
        return Error{file + ": field '" + key + "' appears twice at line " + std::to_string(it->first.Mark().line + 1) +
                     " (which one is meant?)"};
      }
    }
    MapInfo info;
    const YAML::Node image = root["image"];
    if (!image.IsDefined() || image.IsNull()) return field_error(file, "image", "missing");
    if (!image.IsScalar() || image.Scalar().empty()) return field_error(file, "image", "expected a file name, got " + shown(image));
    info.image = image.Scalar();
    std::filesystem::path p(info.image);
    info.image_path = p.is_absolute() ? p.string() : (std::filesystem::path(file).parent_path() / p).string();
    // Beside the YAML as named, as map_server reads it; a YAML read through a symbolic link whose
    // image is only beside the file the link names (where save_map writes it) is found there.
    if (std::error_code ec; !p.is_absolute() && !std::filesystem::exists(info.image_path, ec)) {
      const auto beside_target = std::filesystem::path(sibling_anchor(file)).parent_path() / p;
      if (std::filesystem::exists(beside_target, ec)) info.image_path = beside_target.string();
    }

    auto res = number_field(root, file, "resolution");
    if (!res) return res.error();
    if (res.value() <= 0.0) return field_error(file, "resolution", "must be > 0 (metres per pixel), got " + fmt(res.value()));
    if (res.value() < kMinResolutionM || res.value() > kMaxResolutionM) {
      return field_error(file, "resolution", "must be " + fmt(kMinResolutionM) + " to " + fmt(kMaxResolutionM) +
                                                 " metres per pixel (a building's map), got " + fmt(res.value()));
    }
    info.resolution = res.value();

    const YAML::Node origin = root["origin"];
    if (!origin.IsDefined() || origin.IsNull()) return field_error(file, "origin", "missing");
    if (!origin.IsSequence() || origin.size() != 3) {
      return field_error(file, "origin", "expected [x, y, yaw], got " + (origin.IsSequence() ? "a list of " + std::to_string(origin.size()) : shown(origin)));
    }
    double o[3];
    for (std::size_t i = 0; i < 3; ++i) {
      if (!origin[i].IsScalar() || !YAML::convert<double>::decode(origin[i], o[i]) || !std::isfinite(o[i])) {
        return field_error(file, "origin", "element " + std::to_string(i) + " is not a finite number: " + shown(origin[i]));
      }
    }
    for (std::size_t i = 0; i < 2; ++i) {
      if (!coord_in_range(o[i])) {
        return field_error(file, "origin", "element " + std::to_string(i) + " must be within +-" + metres(kMaxCoordM) +
                                               " (a building), got " + fmt(o[i]));
      }
    }
    if (std::abs(o[2]) > 2.0 * std::numbers::pi + 1e-9) {
      return field_error(file, "origin", "element 2 (yaw) must be an angle within +-2 pi radians, got " + fmt(o[2]));
    }
    info.origin = {o[0], o[1]};
    info.origin_yaw = o[2];

    const YAML::Node negate = root["negate"];
    if (!negate.IsDefined() || negate.IsNull()) return field_error(file, "negate", "missing");
    int neg_int = -1;
    bool neg_bool = false;
    if (negate.IsScalar() && YAML::convert<int>::decode(negate, neg_int) && (neg_int == 0 || neg_int == 1)) {
      info.negate = neg_int == 1;
    } else if (negate.IsScalar() && YAML::convert<bool>::decode(negate, neg_bool)) {
      info.negate = neg_bool;
    } else {
      return field_error(file, "negate", "expected 0 or 1, got " + shown(negate));
    }

    auto occ = number_field(root, file, "occupied_thresh");
    if (!occ) return occ.error();
    auto fre = number_field(root, file, "free_thresh");
    if (!fre) return fre.error();
    if (occ.value() < 0.0 || occ.value() > 1.0) return field_error(file, "occupied_thresh", "must be in [0, 1], got " + fmt(occ.value()));
    if (fre.value() < 0.0 || fre.value() > 1.0) return field_error(file, "free_thresh", "must be in [0, 1], got " + fmt(fre.value()));
    if (fre.value() > occ.value()) {
      return field_error(file, "free_thresh", "must not exceed occupied_thresh (" + fmt(occ.value()) + "), got " + fmt(fre.value()));
    }
    info.occupied_thresh = occ.value();
    info.free_thresh = fre.value();

    const YAML::Node mode = root["mode"];
    if (mode.IsDefined() && !mode.IsNull()) {
      const std::string m = mode.IsScalar() ? mode.Scalar() : "";
      if (m == "trinary") info.mode = MapMode::kTrinary;
      else if (m == "scale") info.mode = MapMode::kScale;
      else if (m == "raw") info.mode = MapMode::kRaw;
      else return field_error(file, "mode", "unsupported mode " + shown(mode) + " (trinary, scale or raw)");
    }
    return info;
  } catch (const std::exception& e) {
    return Error{file + ": " + e.what()};
  }
}

OccupancyGrid grid_from_image(const RasterImage& img, const MapInfo& info) {
  OccupancyGrid grid(img.width, img.height, info.resolution, info.origin, Cell::kUnknown);
  const bool alpha = img.has_alpha();
  // map_server averages the alpha channel in with the colours in trinary mode (a quirk it keeps
  // for compatibility); in scale and raw modes only the colour channels count. Both map_servers
  // see a grey pixel as three equal colours (ROS 1 converts grey+alpha to RGBA, ROS 2 reads red,
  // green and blue), so grey+alpha averages as (3 g + a) / 4, not (g + a) / 2.
  const bool grey = img.channels <= 2;
  const int colours = grey ? 1 : 3;
  const bool with_alpha = alpha && info.mode == MapMode::kTrinary;
  const double weight = grey ? 3.0 : 1.0;  // each colour sample stands for this many channels
  const double count = 3.0 + (with_alpha ? 1.0 : 0.0);
  const double to_255 = 255.0 / img.maxval;
  for (int j = 0; j < img.height; ++j) {
    for (int i = 0; i < img.width; ++i) {
      double sum = 0.0;
      for (int k = 0; k < colours; ++k) sum += weight * img.sample(i, j, k);
      if (with_alpha) sum += img.sample(i, j, img.channels - 1);
      double v = sum / count * to_255;
      if (info.negate) v = 255.0 - v;
      Cell c = Cell::kUnknown;
      if (info.mode == MapMode::kRaw) {
        // ROS stores the value as an int8 occupancy: 0..100 percent, -1 (255) unknown.
        const int p = static_cast<int>(v);
        if (p <= 100) {
          const double occ = p / 100.0;
          c = occ > info.occupied_thresh ? Cell::kOccupied : occ < info.free_thresh ? Cell::kFree : Cell::kUnknown;
        }
      } else {
        const double occ = (255.0 - v) / 255.0;
        if (occ > info.occupied_thresh) c = Cell::kOccupied;
        else if (occ < info.free_thresh) c = Cell::kFree;
        // Between the thresholds: unknown in trinary mode; in scale mode map_server writes a
        // probability 1..99, which a free/occupied/unknown grid keeps as unknown (not known free).
      }
      grid.set({i, img.height - 1 - j}, c);
    }
  }
  return grid;
}

Result<LoadedMap> load_map(const std::string& yaml_path, ImageLimits limits) {
  auto text = read_file(yaml_path, kMaxMapYamlBytes);
  if (!text) return Error{"map YAML: " + text.error().message};
  const std::string_view sv(reinterpret_cast<const char*>(text.value().data()), text.value().size());
  auto info = parse_map_yaml(sv, yaml_path);
  if (!info) return info.error();
  auto bytes = read_file(info.value().image_path, kMaxMapImageBytes);
  if (!bytes) return field_error(yaml_path, "image", bytes.error().message);
  auto img = decode_image(bytes.value(), info.value().image_path, limits);
  if (!img) return field_error(yaml_path, "image", img.error().message);
  // The map's far corner must be within a building's bounds too (the origin alone does not say).
  const MapInfo& mi = info.value();
  const double far_x = mi.origin.x + img.value().width * mi.resolution, far_y = mi.origin.y + img.value().height * mi.resolution;
  if (!coord_in_range(far_x) || !coord_in_range(far_y)) {
    return Error{yaml_path + ": the map reaches (" + fmt(far_x) + ", " + fmt(far_y) + ") m: " + std::to_string(img.value().width) +
                 " x " + std::to_string(img.value().height) + " pixels at " + fmt(mi.resolution) +
                 " m from the origin, beyond +-" + metres(kMaxCoordM) + " (a building)"};
  }
  LoadedMap map;
  map.grid = grid_from_image(img.value(), info.value());
  map.info = std::move(info.value());
  return map;
}

std::vector<std::uint8_t> encode_pgm(const OccupancyGrid& grid) {
  const std::string header = "P5\n# commap occupancy grid: 254 free, 0 occupied, 205 unknown\n" +
                             std::to_string(grid.width()) + " " + std::to_string(grid.height()) + "\n255\n";
  std::vector<std::uint8_t> out(header.begin(), header.end());
  out.reserve(out.size() + static_cast<std::size_t>(grid.width()) * static_cast<std::size_t>(grid.height()));
  for (int j = 0; j < grid.height(); ++j) {
    const int row = grid.height() - 1 - j;  // the image's first row is the map's top row
    for (int col = 0; col < grid.width(); ++col) {
      const Cell c = grid.at({col, row});
      out.push_back(c == Cell::kFree ? 254 : c == Cell::kOccupied ? 0 : 205);
    }
  }
  return out;
}

std::string map_yaml_text(const OccupancyGrid& grid, std::string_view image_name) {
  return "image: " + std::string(image_name) + "\nresolution: " + fmt(grid.resolution()) + "\norigin: [" +
         fmt(grid.origin().x) + ", " + fmt(grid.origin().y) + ", 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
         "free_thresh: 0.196\nmode: trinary\n";
}

Status save_map(const OccupancyGrid& grid, const std::string& yaml_path) {
  const std::filesystem::path yp(yaml_path);
  // The image goes beside the file the YAML is written to: through a symbolic link, beside the
  // file it names (written_path), which is where the YAML's relative image name points.
  const std::filesystem::path written(sibling_anchor(yaml_path));
  const std::filesystem::path image = written.parent_path() / (written.stem().string() + ".pgm");
  // A link named .yaml to a file named .pgm: the YAML would be written over its own image.
  if (same_output(image.string(), yaml_path))
    return Error{yaml_path + ": is the file " + image.string() + ", where its image would go; write the YAML to a .yaml file"};
  // Each file through a temporary and a rename (common/file_io.hpp): a full disk leaves the old
  // files whole. The image goes first, so the YAML never names an image that is not there.
  const auto pgm = encode_pgm(grid);
  if (auto s = write_file_atomic(image.string(), pgm); !s) return Error{"cannot write: " + s.error().message};
  const std::string yaml = map_yaml_text(grid, image.filename().string());
  if (auto s = write_file_atomic(yp.string(), {reinterpret_cast<const std::uint8_t*>(yaml.data()), yaml.size()}); !s)
    return Error{"cannot write: " + s.error().message};
  return Done{};
}

}  // namespace commap::planning
