// The termios serial port (see termios_serial.hpp).
#include "hal/linux/termios_serial.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace commap::hal {

TermiosSerial::TermiosSerial(const char* path, Nanos retry) : retry_(retry) {
  std::snprintf(path_, sizeof path_, "%s", path);
}

TermiosSerial::~TermiosSerial() {
  if (fd_ >= 0) ::close(fd_);
}

void TermiosSerial::fail(const char* what, int err) {
  // strerrordesc_np returns a static string: no allocation and no locale lookup.
  const char* desc = ::strerrordesc_np(err);
  status_.set_error("%s: %s: %s", path_, what, desc != nullptr ? desc : "unknown error");
}

void TermiosSerial::close_port() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  status_.connected = false;
}

bool TermiosSerial::open_port() {
  const int fd = ::open(path_, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) { fail("open", errno); return false; }
  termios tio{};
  if (!::isatty(fd) || ::tcgetattr(fd, &tio) != 0) {
    // A device node pointing at something that is not a serial port: say so, never crash.
    fail("not a serial port", errno != 0 ? errno : ENOTTY);
    ::close(fd);
    return false;
  }
  ::cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | CSTOPB | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, B115200) != 0 || ::cfsetospeed(&tio, B115200) != 0 ||
      ::tcsetattr(fd, TCSANOW, &tio) != 0) {
    fail("tcsetattr 115200 8N1 raw", errno);
    ::close(fd);
    return false;
  }
  // Drop what queued up while nobody listened: it is old, and may be half a frame.
  ::tcflush(fd, TCIOFLUSH);
  fd_ = fd;
  return true;
}

void TermiosSerial::maintain(Nanos now) {
  if (fd_ >= 0) return;
  if (attempted_ && now - last_attempt_ < retry_) return;
  attempted_ = true;
  last_attempt_ = now;
  if (!open_port()) { ++status_.open_failures; return; }
  if (status_.opens > 0) ++status_.reconnects;
  ++status_.opens;
  status_.connected = true;
  status_.last_error[0] = '\0';
}

std::size_t TermiosSerial::read_some(std::span<std::uint8_t> buf) {
  if (fd_ < 0 || buf.empty()) return 0;
  // A hung-up tty (USB unplugged, pty master gone) reads as 0 bytes like an idle one; poll
  // tells them apart.
  pollfd p{fd_, POLLIN, 0};
  const int pr = ::poll(&p, 1, 0);
  if (pr < 0) {
    if (errno == EINTR) return 0;
    ++status_.errors;
    fail("poll", errno);
    close_port();
    return 0;
  }
  if (pr == 0) return 0;
  if ((p.revents & POLLIN) == 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) {
    ++status_.errors;
    fail("device hung up", (p.revents & POLLNVAL) != 0 ? EBADF : EIO);
    close_port();
    return 0;
  }
  const ssize_t n = ::read(fd_, buf.data(), buf.size());
  if (n > 0) { status_.bytes_read += static_cast<std::uint64_t>(n); return static_cast<std::size_t>(n); }
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
  ++status_.errors;
  if (n == 0) fail("read", EIO); else fail("read", errno);
  close_port();
  return 0;
}

bool TermiosSerial::write_all(std::span<const std::uint8_t> bytes) {
  if (fd_ < 0) return false;
  std::size_t done = 0;
  // A command frame is at most 19 bytes; a full output queue is an error, not a wait.
  for (int tries = 0; done < bytes.size() && tries < 4; ++tries) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) { done += static_cast<std::size_t>(n); continue; }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EAGAIN) break;
    ++status_.errors;
    fail("write", n < 0 ? errno : EIO);
    close_port();
    return false;
  }
  status_.bytes_written += done;
  if (done < bytes.size()) {
    ++status_.errors;
    fail("write: output queue full", EAGAIN);
    return false;
  }
  return true;
}

}  // namespace commap::hal
