// Where the tests place a team: free places 1 m apart nearest the map's lower-left corner, in
// its largest free component, with half a metre of clearance (the seed's robots start together
// near one corner). Shared by the firmware's team harness and the two-process test.
#pragma once

#include <vector>

#include "common/vec2.hpp"
#include "planning/free_space.hpp"

namespace commap::test {

std::vector<Vec2> corner_starts(const planning::FreeSpace& fs, int n);

}  // namespace commap::test
