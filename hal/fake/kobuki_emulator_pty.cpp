// The pseudo-terminal transport of the emulator (see kobuki_emulator_pty.hpp).
#include "hal/fake/kobuki_emulator_pty.hpp"

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace commap::hal::fake {

KobukiEmulatorPty::KobukiEmulatorPty(KobukiEmulator& emulator, const char* link_path) : emulator_(emulator) {
  std::snprintf(link_, sizeof link_, "%s", link_path);
  replug();
}

KobukiEmulatorPty::~KobukiEmulatorPty() { unplug(); }

bool KobukiEmulatorPty::replug() {
  if (master_ >= 0) return true;
  int m = -1, s = -1;
  if (::openpty(&m, &s, slave_name_, nullptr, nullptr) != 0) {
    std::snprintf(error_, sizeof error_, "openpty: %s", ::strerrordesc_np(errno));
    return false;
  }
  // Raw before anyone else opens it: a cooked line discipline would echo and translate bytes.
  termios tio{};
  ::tcgetattr(s, &tio);
  ::cfmakeraw(&tio);
  ::tcsetattr(s, TCSANOW, &tio);
  ::fcntl(m, F_SETFL, ::fcntl(m, F_GETFL) | O_NONBLOCK);
  ::fcntl(m, F_SETFD, FD_CLOEXEC);
  ::fcntl(s, F_SETFD, FD_CLOEXEC);
  ::unlink(link_);
  if (::symlink(slave_name_, link_) != 0) {
    std::snprintf(error_, sizeof error_, "symlink %s: %s", link_, ::strerrordesc_np(errno));
    ::close(m);
    ::close(s);
    return false;
  }
  master_ = m;
  slave_ = s;
  pending_size_ = 0;
  emulator_.clear_output();
  error_[0] = '\0';
  return true;
}

void KobukiEmulatorPty::unplug() {
  ::unlink(link_);
  if (master_ >= 0) ::close(master_);
  if (slave_ >= 0) ::close(slave_);
  master_ = slave_ = -1;
  pending_size_ = 0;
}

void KobukiEmulatorPty::pump() {
  if (master_ < 0) return;
  std::uint8_t in[512];
  for (;;) {
    const ssize_t n = ::read(master_, in, sizeof in);
    if (n <= 0) break;
    emulator_.receive(std::span<const std::uint8_t>(in, static_cast<std::size_t>(n)));
  }
  for (;;) {
    if (pending_size_ == 0) {
      pending_size_ = emulator_.take_output(pending_);
      if (pending_size_ == 0) break;
    }
    const ssize_t n = ::write(master_, pending_.data(), pending_size_);
    if (n <= 0) {
      // Nobody is reading the slave: its queue is full. A real FTDI drops, and so do we.
      if (n < 0 && errno == EAGAIN) { dropped_ += pending_size_; pending_size_ = 0; }
      break;
    }
    const auto w = static_cast<std::size_t>(n);
    std::memmove(pending_.data(), pending_.data() + w, pending_size_ - w);
    pending_size_ -= w;
  }
}

}  // namespace commap::hal::fake
