// The Linux serial port: a termios device (115200 8N1, raw, non-blocking) that survives the
// device being absent at start, unplugged and replugged: it closes on any error or hang-up and
// reopens the path periodically, and says what happened in its status.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hal/serial_port.hpp"

namespace commap::hal {

class TermiosSerial final : public SerialPort {
 public:
  // path: the device node (e.g. /dev/kobuki); copied. retry: time between reopen attempts.
  explicit TermiosSerial(const char* path, Nanos retry = 500 * kNanosPerMilli);
  ~TermiosSerial() override;
  TermiosSerial(const TermiosSerial&) = delete;
  TermiosSerial& operator=(const TermiosSerial&) = delete;

  void maintain(Nanos now) override;
  std::size_t read_some(std::span<std::uint8_t> buf) override;
  bool write_all(std::span<const std::uint8_t> bytes) override;
  const SerialStatus& status() const override { return status_; }

  const char* path() const { return path_; }
  // Closes the device now (the next maintain() after the retry period reopens it).
  void close_port();

 private:
  bool open_port();
  void fail(const char* what, int err);

  char path_[256] = {};
  Nanos retry_;
  Nanos last_attempt_ = 0;
  bool attempted_ = false;
  int fd_ = -1;
  SerialStatus status_;
};

}  // namespace commap::hal
