// The emulator behind a real pseudo-terminal (openpty), so the real termios driver can be tested
// against it. The slave is reachable through a symlink (as udev makes /dev/kobuki); unplug()
// closes the pty and removes the link, replug() opens a new pty and points the link at it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "hal/fake/kobuki_emulator.hpp"

namespace commap::hal::fake {

class KobukiEmulatorPty {
 public:
  // link_path: where the symlink to the slave is made (replaced if present).
  KobukiEmulatorPty(KobukiEmulator& emulator, const char* link_path);
  ~KobukiEmulatorPty();
  KobukiEmulatorPty(const KobukiEmulatorPty&) = delete;
  KobukiEmulatorPty& operator=(const KobukiEmulatorPty&) = delete;

  // Moves bytes both ways between the pty master and the emulator, without blocking. Bytes the
  // pty cannot take now wait in a small buffer (then are dropped, as a full FTDI would).
  void pump();
  void unplug();
  bool replug();
  bool plugged() const { return master_ >= 0; }
  const char* link_path() const { return link_; }
  const char* slave_path() const { return slave_name_; }
  // Last error opening the pty (empty when none).
  const char* error() const { return error_; }
  std::uint64_t dropped_bytes() const { return dropped_; }

 private:
  KobukiEmulator& emulator_;
  char link_[256] = {};
  char slave_name_[128] = {};
  char error_[320] = {};
  int master_ = -1;
  int slave_ = -1;  // held open so the master never sees "no slave" and the termios stays raw
  std::array<std::uint8_t, 4096> pending_{};
  std::size_t pending_size_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace commap::hal::fake
