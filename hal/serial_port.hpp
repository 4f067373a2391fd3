// The serial port interface: non-blocking byte I/O plus a status that says whether the device
// is there. Implemented by the termios driver (hal/linux/termios_serial.hpp) and by the
// emulator's in-memory pipe (hal/fake/kobuki_emulator.hpp). Nothing here allocates.
#pragma once

#include <cstddef>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <span>

#include "hal/clock.hpp"

namespace commap::hal {

struct SerialStatus {
  bool connected = false;
  std::uint64_t opens = 0;          // successful opens, the first one included
  std::uint64_t reconnects = 0;     // successful opens after a loss of the device
  std::uint64_t open_failures = 0;  // attempts that found no usable device
  std::uint64_t errors = 0;         // read/write errors and hang-ups (each one closes the port)
  std::uint64_t bytes_read = 0;
  std::uint64_t bytes_written = 0;
  char last_error[320] = {};        // human-readable, names the device; empty when none

  __attribute__((format(printf, 2, 3))) void set_error(const char* fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    std::vsnprintf(last_error, sizeof last_error, fmt, ap);
    va_end(ap);
  }
};

class SerialPort {
 public:
  virtual ~SerialPort() = default;
  // Keeps the link up: when closed, tries to (re)open the device if its retry period has passed
  // since the last attempt. Bounded time (one open() and tcsetattr(), never a wait).
  virtual void maintain(Nanos now) = 0;
  // Copies up to buf.size() bytes that are available now; 0 when none or disconnected.
  virtual std::size_t read_some(std::span<std::uint8_t> buf) = 0;
  // Writes all bytes now or returns false (disconnected, or the device refused them).
  virtual bool write_all(std::span<const std::uint8_t> bytes) = 0;
  virtual const SerialStatus& status() const = 0;
};

}  // namespace commap::hal
