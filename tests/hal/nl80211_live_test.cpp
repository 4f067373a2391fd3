// The live nl80211 path on a machine that may have no WiFi: opening a missing interface or a
// wired one fails with a clear message (the program's own tests: tests/tools/commap_rssi_test.cpp).
#include <dirent.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <climits>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/nl80211_socket.hpp"

namespace commap::hal {
namespace {

bool is_clear_refusal_of_lo(const std::string& e) {
  return e.find("nl80211 not available") != std::string::npos ||
         e.find("lo is not a wireless interface") != std::string::npos;
}

TEST(Nl80211Live, MissingInterfaceFailsClearly) {
  MonotonicClock clock;
  PeerTable peers;
  auto r = open_nl80211_reader("commapnone0", clock, peers);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "no such interface: commapnone0");
}

TEST(Nl80211Live, WiredInterfaceFailsClearly) {
  MonotonicClock clock;
  PeerTable peers;
  // lo exists everywhere and is never wireless: either the kernel has no nl80211 at all, or
  // the station dump on lo is refused.
  auto r = open_nl80211_reader("lo", clock, peers);
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(is_clear_refusal_of_lo(r.error().message)) << r.error().message;
}

}  // namespace
}  // namespace commap::hal
