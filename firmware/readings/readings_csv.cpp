// The readings CSV of the robot binary's outputs (firmware/readings/readings_csv.hpp).
#include "firmware/readings/readings_csv.hpp"

#include <cinttypes>
#include <cstdio>

#include "common/file_io.hpp"

namespace commap::firmware {

std::string format_readings_csv(std::span<const estimation::Reading> readings) {
  std::string out = kReadingsCsvHeader;
  out += '\n';
  char line[200];
  for (const estimation::Reading& r : readings) {
    // Millimetres and hundredths of a dB: finer than the pose or the radio resolves.
    std::snprintf(line, sizeof line, "%.3f,%.3f,%.3f,%.3f,%.2f,%u,%u,%" PRIu32 "\n", r.pair.src.x, r.pair.src.y,
                  r.pair.dst.x, r.pair.dst.y, r.rssi_dbm, static_cast<unsigned>(r.pair.walls),
                  static_cast<unsigned>(r.robot), r.seq);
    out += line;
  }
  return out;
}

Status write_readings_csv(const std::string& path, std::span<const estimation::Reading> readings) {
  const std::string text = format_readings_csv(readings);
  return write_file_atomic(path, std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

}  // namespace commap::firmware
