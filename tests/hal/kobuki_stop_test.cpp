// send_stop, the stop helper's one job: a base left driving by a dead process gets zero velocity
// (the emulator keeps its last setpoint otherwise); an absent or unplugged device is an error
// that names it, never a hang.
#include <gtest/gtest.h>

#include <string>

#include "hal/fake/kobuki_emulator.hpp"
#include "hal/fake/kobuki_emulator_pipe.hpp"
#include "hal/fake/virtual_clock.hpp"
#include "hal/kobuki/commands.hpp"
#include "hal/kobuki/stop_base.hpp"
#include "hal/linux/termios_serial.hpp"

namespace commap::hal {
namespace {

TEST(KobukiStop, ZeroesABaseLeftDriving) {
  fake::KobukiEmulator emu;
  emu.receive(kobuki::encode(kobuki::BaseControl{250, 400}).span());  // an arc, as a killed firmware left it
  emu.step(500 * kNanosPerMilli);
  ASSERT_GT(emu.right_speed_m_s(), 0.1);
  fake::KobukiEmulatorPipe pipe(emu);
  VirtualClock clock(0, VirtualClock::SleepPolicy::kAdvance);
  const Status s = kobuki::send_stop(pipe, clock, "pipe");
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(emu.left_speed_m_s(), 0.0);
  EXPECT_EQ(emu.right_speed_m_s(), 0.0);
  EXPECT_EQ(emu.counters().base_controls, static_cast<std::uint64_t>(1 + kobuki::kStopFrames));
  // The repeats take (frames - 1) spacings: well inside the second the unit allows.
  EXPECT_EQ(clock.now(), (kobuki::kStopFrames - 1) * kobuki::kStopSpacing);
}

TEST(KobukiStop, AnAbsentDeviceIsAnErrorNamingIt) {
  TermiosSerial port("/nonexistent/kobuki");
  VirtualClock clock(0, VirtualClock::SleepPolicy::kAdvance);
  const Status s = kobuki::send_stop(port, clock, "/nonexistent/kobuki");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("/nonexistent/kobuki"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("No such file"), std::string::npos) << s.error().message;
}

TEST(KobukiStop, AnUnpluggedPipeIsAnError) {
  fake::KobukiEmulator emu;
  fake::KobukiEmulatorPipe pipe(emu);
  pipe.unplug();
  VirtualClock clock(0, VirtualClock::SleepPolicy::kAdvance);
  const Status s = kobuki::send_stop(pipe, clock, "pipe");
  EXPECT_FALSE(s.ok());
}

}  // namespace
}  // namespace commap::hal
