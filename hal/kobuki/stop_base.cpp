// send_stop: zero Base Control frames on a freshly opened port (hal/kobuki/stop_base.hpp).
#include "hal/kobuki/stop_base.hpp"

#include <string>

#include "hal/kobuki/commands.hpp"

namespace commap::hal::kobuki {

Status send_stop(SerialPort& port, Clock& clock, const char* device) {
  port.maintain(clock.now());
  if (!port.status().connected) {
    // The port's error text names the device already.
    if (port.status().last_error[0] != '\0') return Error{port.status().last_error};
    return Error{std::string(device) + ": cannot open"};
  }
  const FrameBuffer stop = encode(BaseControl{0, 0});
  int sent = 0;
  for (int i = 0; i < kStopFrames; ++i) {
    if (i > 0) clock.sleep_until(clock.now() + kStopSpacing);
    if (port.write_all(stop.span())) ++sent;
    // Feedback the base streams meanwhile is read and dropped, so the pty or USB buffer never
    // fills and blocks the writes.
    std::uint8_t sink[512];
    while (port.read_some(sink) > 0) {
    }
  }
  if (sent == 0) {
    if (port.status().last_error[0] != '\0') return Error{std::string("zero velocity not sent: ") + port.status().last_error};
    return Error{std::string(device) + ": zero velocity not sent: write refused"};
  }
  return Done{};
}

}  // namespace commap::hal::kobuki
