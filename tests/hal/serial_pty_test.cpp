// The real termios serial driver and the Kobuki base driver against the emulator over a real
// pseudo-terminal: line settings, driving with odometry, unplug and replug, a base that is off
// (or absent) at start, and a device node that is not a serial port. Virtual time drives the
// emulator and the driver; the pty itself is real, so each step waits briefly for its bytes.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <string>

#include "hal/fake/kobuki_emulator.hpp"
#include "hal/fake/kobuki_emulator_pty.hpp"
#include "estimation/pose/odometry.hpp"
#include "hal/kobuki/kobuki_base.hpp"
#include "hal/linux/termios_serial.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::hal {
namespace {

constexpr Nanos kMs = kNanosPerMilli;

std::string link_path(const char* name) {
  return ::testing::TempDir() + "kobuki-" + std::to_string(::getpid()) + "-" + name;
}

struct PtyRig {
  explicit PtyRig(const char* name, bool plugged = true)
      : path(link_path(name)), pty(emu, path.c_str()), serial(path.c_str(), 200 * kMs), base(serial) {
    if (!plugged) pty.unplug();
  }
  void run(Nanos duration, double v = 0, double w = 0) {
    const Nanos end = t + duration;
    Nanos next_refresh = t;
    while (t < end) {
      if (t >= next_refresh) { base.set_velocity(v, w, t); next_refresh += 100 * kMs; }
      emu.step(10 * kMs);
      t += 10 * kMs;
      pty.pump();
      ::usleep(300);  // the pty hands bytes to the other side asynchronously
      {
        // Only the driver's poll is loop code; the emulator and the test may allocate.
        test::HeapTripwire wire(test::HeapTripwire::Mode::kCount);
        base.poll(t);
        // The base publishes raw samples; the robot's estimator integrates them (also loop code).
        OdometryReading buf[kobuki::KobukiBase::kOdometryQueue];
        const std::size_t n = base.take_odometry(buf);
        for (std::size_t i = 0; i < n; ++i) odo.update(buf[i]);
        poll_allocations += wire.violations();
      }
      pty.pump();
    }
  }
  std::string path;
  fake::KobukiEmulator emu;
  fake::KobukiEmulatorPty pty;
  TermiosSerial serial;
  kobuki::KobukiBase base;
  estimation::Odometry odo;
  Nanos t = 0;
  std::uint64_t poll_allocations = 0;
};

TEST(SerialPty, OpensRaw115200AndDrivesTheEmulator) {
  PtyRig r("drive");
  ASSERT_STREQ(r.pty.error(), "");
  r.run(100 * kMs);
  ASSERT_TRUE(r.serial.status().connected) << r.serial.status().last_error;
  // The line settings are the tty's, so another descriptor on the same slave sees them.
  const int fd = ::open(r.pty.slave_path(), O_RDONLY | O_NOCTTY | O_NONBLOCK);
  ASSERT_GE(fd, 0);
  termios tio{};
  ASSERT_EQ(::tcgetattr(fd, &tio), 0);
  ::close(fd);
  EXPECT_EQ(::cfgetispeed(&tio), static_cast<speed_t>(B115200));
  EXPECT_EQ(::cfgetospeed(&tio), static_cast<speed_t>(B115200));
  EXPECT_EQ(tio.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(tio.c_cflag & (PARENB | CSTOPB | CRTSCTS), 0u);
  EXPECT_EQ(tio.c_lflag & (ICANON | ECHO | ISIG), 0u);
  EXPECT_EQ(tio.c_iflag & (IXON | ICRNL), 0u);
  EXPECT_EQ(tio.c_oflag & OPOST, 0u);
  EXPECT_EQ(tio.c_cc[VMIN], 0);

  r.run(3000 * kMs, 0.2, 0.4);
  r.run(500 * kMs, 0.0, 0.0);
  const BaseState& s = r.base.state();
  EXPECT_TRUE(s.streaming);
  EXPECT_EQ(s.firmware, FirmwareCheck::kOk);
  EXPECT_GT(s.feedback_frames, 150u);
  EXPECT_GT(std::hypot(r.emu.true_pose().x, r.emu.true_pose().y), 0.4);
  EXPECT_NEAR(r.odo.pose().x, r.emu.true_pose().x, 0.01);
  EXPECT_NEAR(r.odo.pose().y, r.emu.true_pose().y, 0.01);
  EXPECT_NEAR(wrap_angle(r.odo.pose().yaw - r.emu.true_pose().yaw), 0.0, 0.005);
  EXPECT_EQ(r.serial.status().opens, 1u);
  EXPECT_EQ(r.serial.status().errors, 0u);
  EXPECT_GT(r.emu.counters().base_controls, 150u);
  EXPECT_EQ(r.emu.counters().malformed_commands, 0u);
  EXPECT_EQ(r.poll_allocations, 0u);
}

TEST(SerialPty, SurvivesUnplugAndReplug) {
  PtyRig r("replug");
  r.run(1000 * kMs, 0.2, 0.0);
  ASSERT_TRUE(r.base.state().streaming);
  r.pty.unplug();
  r.run(1000 * kMs, 0.2, 0.0);
  EXPECT_FALSE(r.serial.status().connected);
  EXPECT_FALSE(r.base.state().connected);
  EXPECT_GE(r.serial.status().errors, 1u);
  EXPECT_GE(r.serial.status().open_failures, 2u);  // retried every 200 ms while gone
  const std::string err = r.serial.status().last_error;
  EXPECT_NE(err.find(r.path), std::string::npos) << err;
  EXPECT_NE(err.find("No such file or directory"), std::string::npos) << err;
  EXPECT_NE(std::strstr(r.base.state().status, "serial port down"), nullptr);

  ASSERT_TRUE(r.pty.replug()) << r.pty.error();
  r.run(1500 * kMs, 0.2, 0.0);
  const BaseState& s = r.base.state();
  EXPECT_TRUE(s.connected);
  EXPECT_TRUE(s.streaming);
  EXPECT_EQ(s.firmware, FirmwareCheck::kOk);
  EXPECT_EQ(r.serial.status().reconnects, 1u);
  EXPECT_STREQ(s.status, "");
  EXPECT_GT(r.emu.base_control().speed_mm_s, 0);
  // Reading, writing, losing the device and reopening it never touched the heap.
  EXPECT_EQ(r.poll_allocations, 0u);
}

TEST(SerialPty, BaseAbsentThenOffThenOn) {
  PtyRig r("late", false);
  r.emu.set_powered(false);
  r.run(500 * kMs, 0.2, 0.0);
  EXPECT_FALSE(r.serial.status().connected);
  EXPECT_NE(std::strstr(r.base.state().status, "open: No such file or directory"), nullptr)
      << r.base.state().status;
  // The cable goes in, the base is still off: the port opens, nothing streams.
  ASSERT_TRUE(r.pty.replug());
  r.run(1200 * kMs, 0.2, 0.0);
  EXPECT_TRUE(r.serial.status().connected);
  EXPECT_FALSE(r.base.state().streaming);
  EXPECT_STREQ(r.base.state().status, "no feedback from the base yet (is it switched on?)");
  r.emu.set_powered(true);
  r.run(1500 * kMs, 0.2, 0.0);
  EXPECT_TRUE(r.base.state().streaming);
  EXPECT_EQ(r.base.state().firmware, FirmwareCheck::kOk);
  EXPECT_GT(r.emu.true_pose().x, 0.1);
  r.run(300 * kMs, 0.0, 0.0);
  EXPECT_NEAR(r.odo.pose().x, r.emu.true_pose().x, 0.01);
}

TEST(SerialPty, DeviceThatIsNotASerialPort) {
  TermiosSerial serial("/dev/null", 100 * kMs);
  serial.maintain(0);
  EXPECT_FALSE(serial.status().connected);
  EXPECT_EQ(serial.status().open_failures, 1u);
  EXPECT_NE(std::strstr(serial.status().last_error, "/dev/null: not a serial port"), nullptr)
      << serial.status().last_error;
  std::uint8_t buf[8];
  EXPECT_EQ(serial.read_some(buf), 0u);
  EXPECT_FALSE(serial.write_all(buf));
  serial.maintain(50 * kMs);  // within the retry period: no new attempt
  EXPECT_EQ(serial.status().open_failures, 1u);
  serial.maintain(100 * kMs);
  EXPECT_EQ(serial.status().open_failures, 2u);
}

}  // namespace
}  // namespace commap::hal
