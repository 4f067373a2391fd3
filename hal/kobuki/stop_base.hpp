// Zeroing a Kobuki from outside the firmware: what the robot's stop helper (`commap --stop-base`,
// the systemd unit's ExecStopPost) sends after the process ended, however it ended. The base
// has no command timeout of its own and keeps its last setpoint, so nothing else stops it.
#pragma once

#include "common/result.hpp"
#include "hal/clock.hpp"
#include "hal/serial_port.hpp"

namespace commap::hal::kobuki {

// Zero velocity is sent this many times, this far apart: one frame is enough for a base that
// listens; the repeats ride over a frame lost to a USB hiccup or a base still finishing one.
inline constexpr int kStopFrames = 5;
inline constexpr Nanos kStopSpacing = 20 * kNanosPerMilli;

// Opens the port (one attempt), sends the zero Base Control frames, and says whether they went
// out: an error names the device and why (absent, not a serial port, write refused).
Status send_stop(SerialPort& port, Clock& clock, const char* device);

}  // namespace commap::hal::kobuki
