// The emulator behind an in-memory SerialPort: what the driver writes goes straight into the
// emulator, what the emulator queued comes out of read_some(). unplug() and replug() emulate
// the cable; the port reconnects in maintain() like the termios one does.
#pragma once

#include "hal/fake/kobuki_emulator.hpp"
#include "hal/serial_port.hpp"

namespace commap::hal::fake {

class KobukiEmulatorPipe final : public SerialPort {
 public:
  explicit KobukiEmulatorPipe(KobukiEmulator& emulator) : emulator_(emulator) {}

  void maintain(Nanos now) override;
  std::size_t read_some(std::span<std::uint8_t> buf) override;
  bool write_all(std::span<const std::uint8_t> bytes) override;
  const SerialStatus& status() const override { return status_; }

  void unplug();
  void replug() { plugged_ = true; }

 private:
  KobukiEmulator& emulator_;
  bool plugged_ = true;
  SerialStatus status_;
};

}  // namespace commap::hal::fake
