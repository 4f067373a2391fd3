// commap-map readings: the readings a .cmap holds, as the readings CSV commap-map fit reads
// (with their ids), so a mission's map can be looked at, refitted or exported (commap-bag).
#include <charconv>

#include "tools/commap-map/map_tool.hpp"

namespace commap::map_tool {
namespace {

// The shortest decimal that reads back as the same double: the CSV is the stored values exactly.
void put(double v, char sep) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf - 1, v);
  *r.ptr = '\0';
  std::printf("%s%c", buf, sep);
}

}  // namespace

int run_readings(const std::string& cmap, bool censored) {
  estimation::MapMeta meta;
  auto map = load_cmap(cmap, meta);
  if (!map) return 1;
  const auto& store = map->store();
  if (store.size() + store.censored_size() == 0)
    std::fprintf(stderr, "commap-map: %s: holds no readings (saved with --no-readings?)\n", cmap.c_str());
  std::printf("x_src,y_src,x_dst,y_dst,rssi_dbm,robot,seq\n");
  for (const auto& r : censored ? store.censored() : store.readings()) {
    put(r.pair.src.x, ',');
    put(r.pair.src.y, ',');
    put(r.pair.dst.x, ',');
    put(r.pair.dst.y, ',');
    put(r.rssi_dbm, ',');
    std::printf("%u,%u\n", static_cast<unsigned>(r.robot), static_cast<unsigned>(r.seq));
  }
  return 0;
}

}  // namespace commap::map_tool
