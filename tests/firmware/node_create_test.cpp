// Node::create refuses a world it cannot run in with an Error, never an abort: here a free space
// too large for the distance field's 32-bit costs, which a map from outside can be (the loader
// takes 2^26 cells). Before, create() built the field unchecked and relied on its caller's check.
#include "firmware/node.hpp"

#include <gtest/gtest.h>

#include <array>
#include <string>

#include "firmware/mission/config.hpp"
#include "hal/fake/kobuki_emulator.hpp"
#include "hal/fake/kobuki_emulator_pipe.hpp"
#include "hal/fake/signal_feed.hpp"
#include "hal/fake/virtual_clock.hpp"
#include "hal/kobuki/kobuki_base.hpp"
#include "hal/linux/udp_radio.hpp"
#include "planning/free_space.hpp"
#include "planning/occupancy_grid.hpp"
#include "planning/travel_table.hpp"

namespace commap::firmware {
namespace {

TEST(NodeCreate, AFreeSpaceTooLargeForTheDistanceFieldIsAnError) {
  hal::VirtualClock clock(0, hal::VirtualClock::SleepPolicy::kAdvance);
  hal::fake::KobukiEmulator emu;
  hal::fake::KobukiEmulatorPipe pipe(emu);
  hal::kobuki::KobukiBase base(pipe);
  auto rssi = hal::fake::SignalFeedSource::open(0, clock);
  ASSERT_TRUE(rssi.ok()) << rssi.error().message;
  hal::UdpRadioConfig rc;
  rc.bind_address = "127.0.0.1";
  rc.port = 0;
  rc.destination = "127.0.0.1";
  auto radio = hal::UdpRadio::open(rc, clock);
  ASSERT_TRUE(radio.ok()) << radio.error().message;
  const Board board{&clock, &base, rssi.value().get(), radio.value().get()};

  const planning::OccupancyGrid huge(4000, 4000, 1.0, {0, 0}, planning::Cell::kFree);
  const planning::FreeSpace huge_free(huge, 0.0);
  // The travel table is not what is refused: a small one stands in.
  const planning::OccupancyGrid small(50, 50, 0.1, {0, 0}, planning::Cell::kFree);
  const planning::FreeSpace small_free(small);
  auto travel = planning::TravelTable::build(small_free);
  ASSERT_TRUE(travel.ok()) << travel.error().message;
  const World world{&huge, &huge_free, travel.value().get()};

  MissionConfig c;
  c.strategy = Strategy::kRand;
  Member solo;
  solo.id = 0;
  solo.role = Role::kSolo;
  (void)c.team.members.push_back(solo);
  c.self = 0;
  c.start = {2.5, 2.5, 0.0};
  ASSERT_TRUE(check(c).ok()) << check(c).error().message;
  const std::array<std::uint8_t, wire::kKeyBytes> key_bytes{};
  const wire::TeamKey key(key_bytes);
  const auto node = Node::create(c, board, world, key);
  ASSERT_FALSE(node.ok());
  EXPECT_NE(node.error().message.find("the map's free space of " + std::to_string(huge_free.free_cells()) +
                                      " cells is more than the"),
            std::string::npos)
      << node.error().message;
}

}  // namespace
}  // namespace commap::firmware
