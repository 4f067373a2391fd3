// The in-memory transport of the emulator (see kobuki_emulator_pipe.hpp).
#include "hal/fake/kobuki_emulator_pipe.hpp"

namespace commap::hal::fake {

void KobukiEmulatorPipe::maintain(Nanos) {
  if (status_.connected) return;
  if (!plugged_) { ++status_.open_failures; return; }
  if (status_.opens > 0) ++status_.reconnects;
  ++status_.opens;
  status_.connected = true;
  status_.last_error[0] = '\0';
  emulator_.clear_output();
}

void KobukiEmulatorPipe::unplug() {
  plugged_ = false;
  if (status_.connected) ++status_.errors;
  status_.connected = false;
  status_.set_error("emulator pipe: unplugged");
}

std::size_t KobukiEmulatorPipe::read_some(std::span<std::uint8_t> buf) {
  if (!status_.connected) return 0;
  const std::size_t n = emulator_.take_output(buf);
  status_.bytes_read += n;
  return n;
}

bool KobukiEmulatorPipe::write_all(std::span<const std::uint8_t> bytes) {
  if (!status_.connected) return false;
  emulator_.receive(bytes);
  status_.bytes_written += bytes.size();
  return true;
}

}  // namespace commap::hal::fake
