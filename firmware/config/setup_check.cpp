// The start-up checks of the robot binary (firmware/config/setup_check.hpp).
#include "firmware/config/setup_check.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace commap::firmware {

Status check_output_folder(const std::string& dir) {
  const std::string key = "robot.output: " + dir + ": ";
  if (::mkdir(dir.c_str(), 0750) != 0 && errno != EEXIST) {
    return Error{key + "cannot create the folder: " + std::strerror(errno)};
  }
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) return Error{key + std::strerror(errno)};
  if (!S_ISDIR(st.st_mode)) return Error{key + "not a folder (the final map and the reports go in it)"};
  // access(W_OK) would not see a read-only mount under a sandbox nor a full disk's inode table;
  // making a file is the question actually asked at the end.
  std::string probe = dir + "/.commap-write-check.XXXXXX";
  const int fd = ::mkstemp(probe.data());
  if (fd < 0) return Error{key + "cannot write in the folder: " + std::strerror(errno)};
  ::close(fd);
  ::unlink(probe.c_str());
  return Done{};
}

Status check_outputs_are_not_inputs(const std::string& dir, int self,
                                    const std::vector<std::pair<std::string, std::string>>& inputs) {
  const std::string id = std::to_string(self);
  for (const std::string& name : {"readings-" + id + ".csv", "censored-" + id + ".csv", "report-" + id + ".txt", "map-" + id + ".cmap"}) {
    const std::string out = dir + "/" + name;
    struct stat o {};
    if (::stat(out.c_str(), &o) != 0) continue;  // not there yet: nothing of ours to overwrite
    for (const auto& [key, path] : inputs) {
      struct stat i {};
      if (path.empty() || ::stat(path.c_str(), &i) != 0) continue;
      if (i.st_dev == o.st_dev && i.st_ino == o.st_ino) {
        return Error{"robot.output: " + dir + ": its " + name + " is " + key + " " + path +
                     ", which the mission's end would overwrite; choose another folder or rename the file"};
      }
    }
  }
  return Done{};
}

Status check_start(const Pose2& start, const planning::OccupancyGrid& grid, const planning::FreeSpace& free_space) {
  char where[96];
  std::snprintf(where, sizeof where, "mission.start: (%.2f, %.2f)", start.x, start.y);
  const planning::CellIndex c = grid.cell_of({start.x, start.y});
  if (!grid.in_bounds(c)) {
    char extent[160];
    std::snprintf(extent, sizeof extent, " is outside the map (x %.2f..%.2f, y %.2f..%.2f m)", grid.origin().x,
                  grid.origin().x + grid.width_m(), grid.origin().y, grid.origin().y + grid.height_m());
    return Error{std::string(where) + extent};
  }
  if (!grid.is_free(c)) {
    return Error{std::string(where) + " is " + (grid.at(c) == planning::Cell::kOccupied ? "inside a wall" : "in unknown space") +
                 " on the map"};
  }
  if (!free_space.is_free(c)) {
    char why[120];
    std::snprintf(why, sizeof why, " is closer to a wall than the robot's radius (%.2f m): no path can start there",
                  free_space.robot_radius());
    return Error{std::string(where) + why};
  }
  return Done{};
}

Status check_serial(const std::string& device, bool wait, bool* absent) {
  *absent = false;
  const std::string key = "robot.serial: " + device + ": ";
  struct stat st {};
  if (::stat(device.c_str(), &st) != 0) {
    const int e = errno;
    if (e == ENOENT && wait) {
      *absent = true;
      return Done{};
    }
    return Error{key + std::strerror(e) +
                 (e == ENOENT ? " (is the Kobuki plugged in and switched on? robot.wait_for_serial = true starts without it)"
                              : "")};
  }
  const int fd = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return Error{key + "cannot open: " + std::strerror(errno)};
  const bool tty = ::isatty(fd) != 0;
  ::close(fd);
  if (!tty) return Error{key + "not a serial port"};
  return Done{};
}

}  // namespace commap::firmware
