// What a building and a WiFi link can physically be: the bounds every reader of outside input
// (readings CSV, .cmap files, ROS map YAML) checks values against, in one place so they agree.
#pragma once

namespace commap {

// Received signal strength at a receiver, dBm. Below -120 dBm no WiFi receiver decodes a frame;
// above 0 dBm (1 mW received) the antennas would be touching.
inline constexpr double kMinRssiDbm = -120.0;
inline constexpr double kMaxRssiDbm = 0.0;
// A map-frame coordinate, metres: |x| and |y| at most this (100 km, far beyond any building;
// large enough for any origin a real map uses).
inline constexpr double kMaxCoordM = 1e5;
// A map's resolution, metres per cell: 1 mm to 10 m.
inline constexpr double kMinResolutionM = 1e-3;
inline constexpr double kMaxResolutionM = 10.0;

inline bool rssi_in_range(double dbm) { return dbm >= kMinRssiDbm && dbm <= kMaxRssiDbm; }
inline bool coord_in_range(double m) { return m >= -kMaxCoordM && m <= kMaxCoordM; }

}  // namespace commap
