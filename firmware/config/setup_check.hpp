// The checks `commap` makes at start, before it opens the HAL, on what the config names outside
// itself: the serial device, the output folder, the start pose on the map. A setup that cannot
// work is refused with the key and what is wrong (exit 1) instead of running a mission for nothing.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "common/pose.hpp"
#include "common/result.hpp"
#include "planning/free_space.hpp"
#include "planning/occupancy_grid.hpp"

namespace commap::firmware {

// robot.output: created when absent (one level, as the unit's StateDirectory is), then it must be
// a folder this process can create files in (a file is made and removed there).
Status check_output_folder(const std::string& dir);

// The files robot `self` writes into robot.output at the end (readings-ID.csv, censored-ID.csv,
// report-ID.txt, map-ID.cmap) must not be one of the files it reads (`inputs`: a key naming
// each, e.g. "--config", and its path): written, they would replace the config or the team key.
// Compared by device and inode, so any spelling of the same file is seen; an input that does not
// exist is none.
Status check_outputs_are_not_inputs(const std::string& dir, int self,
                                    const std::vector<std::pair<std::string, std::string>>& inputs);

// mission.start: inside the map, on a free cell, and with the robot's footprint clear of walls
// (the free space's configuration space), so that the first path can be planned from it.
Status check_start(const Pose2& start, const planning::OccupancyGrid& grid, const planning::FreeSpace& free_space);

// robot.serial: whether the device exists and is a serial port. Absent is an error unless
// `wait` (robot.wait_for_serial), then Done with *absent set; present but not a tty, or not
// openable (permissions), is an error either way.
Status check_serial(const std::string& device, bool wait, bool* absent);

}  // namespace commap::firmware
