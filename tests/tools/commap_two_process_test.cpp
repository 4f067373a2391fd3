// The real robot binary, twice, on the bench: `commap-sitl --robots 2` (what `make sitl` runs)
// starts two `commap` processes (a PM leader and its follower) on loopback UDP, each driving a
// Kobuki emulator over a real pty and taking its RSSI from the world's signal feed. Run from a
// folder that is not the repository: the robots run a short mission and stop by themselves;
// their reports, readings and the leader's map show authenticated datagrams, readings both ways,
// a plan, an acked directive and a map with both robots' readings. One forged datagram sent to
// the follower mid-run must be counted as forged; SIGUSR1 mid-run must give the leader's report.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "estimation/comm_map.hpp"
#include "estimation/map_file.hpp"
#include "tests/support/error_text.hpp"
#include "tests/tools/robot_harness.hpp"
#include "tests/tools/run_tool.hpp"

namespace commap {
namespace {

constexpr double kTimeoutS = 150.0;  // generous: two cores shared with builds

using test::counter;
using test::run_sitl;
using test::summary_row;

TEST(CommapTwoProcess, APmPairCompletesAShortMissionOverLoopback) {
  if (!std::filesystem::exists(test::tool_path("commap")) || !std::filesystem::exists(test::tool_path("commap-sitl"))) {
    GTEST_SKIP() << "build/commap or build/commap-sitl is not built";
  }
  test::ScratchDir dir("two-process");
  // From a folder that is not the repository's: the bench finds its binaries and maps itself.
  std::filesystem::create_directories(dir("elsewhere"));
  // 0.4 minutes; SIGUSR1 to both at 8 s; one forged datagram to the follower at 10 s.
  const test::SitlRun run = run_sitl("--robots 2 --strategy pm --minutes 0.4 --seed 5 --report-at 0.1333 "
                                     "--forge 1@0.1667 --progress 5 --out '" + dir("sitl") + "'",
                                     dir(""), dir("elsewhere"), kTimeoutS, dir("sitl/robot-0/report-0.txt"));
  ASSERT_EQ(run.status, 0) << run.out;
  std::array<std::string, 2> log, report;
  for (int i = 0; i < 2; ++i) {
    const std::string d = dir("sitl/robot-" + std::to_string(i));
    log[i] = test::slurp(d + "/log.txt");
    EXPECT_NE(log[i].find("mission over"), std::string::npos) << log[i];
    // The generated config is written out as an example, with no absolute path in it.
    const std::string toml = test::slurp(d + "/robot.toml");
    EXPECT_NE(toml.find("serial = \"kobuki\""), std::string::npos) << toml;
    EXPECT_EQ(toml.find(dir("")), std::string::npos) << toml;
    report[i] = test::slurp(d + "/report-" + std::to_string(i) + ".txt");
    ASSERT_FALSE(report[i].empty()) << "robot " << i << " wrote no report; log:\n" << log[i];
    SCOPED_TRACE("robot " + std::to_string(i) + " report:\n" + report[i]);
    EXPECT_GT(counter(report[i], "wire: accepted").value_or(0), 0u);
    EXPECT_GT(counter(report[i], "readings taken").value_or(0), 0u);
    EXPECT_GT(counter(report[i], "relayed in").value_or(0), 0u);
    // Rejections: only the forged datagram, and only at the follower.
    const std::string wire = report[i].substr(report[i].find("wire:"));
    const std::string wire_line = wire.substr(0, wire.find('\n'));
    if (i == 0) {
      EXPECT_EQ(wire_line.find(','), std::string::npos) << "the leader rejected datagrams: " << wire_line;
    } else {
      EXPECT_EQ(counter(wire_line, "forged (tag does not verify)"), std::optional<std::uint64_t>(1)) << wire_line;
      EXPECT_EQ(std::count(wire_line.begin(), wire_line.end(), ','), 1) << "other rejections: " << wire_line;
    }
    // Every robot writes its readings, the follower too.
    const std::string csv = test::slurp(d + "/readings-" + std::to_string(i) + ".csv");
    EXPECT_EQ(csv.rfind("x_src,y_src,x_dst,y_dst,rssi_dbm", 0), 0u) << csv.substr(0, 200);
    EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 1) << "robot " << i << " wrote no reading";
    EXPECT_TRUE(std::filesystem::exists(d + "/censored-" + std::to_string(i) + ".csv"));
  }
  // SIGUSR1 gave a report while the mission ran (the final one says "stopped").
  EXPECT_NE(run.watched.find("robot 0 (leader, pm): mode "), std::string::npos) << run.watched;
  EXPECT_EQ(run.watched.find("mode stopped"), std::string::npos) << run.watched;
  EXPECT_NE(run.watched.find("wire: accepted"), std::string::npos) << run.watched;
  // The leader planned and its follower acked a directive.
  EXPECT_GT(counter(report[0], "plans").value_or(0), 0u) << report[0];
  EXPECT_GT(counter(report[0], "acked").value_or(0), 0u) << report[0];
  // They drove (the bench's true trajectories), and the picture of them is there.
  const std::string summary = test::slurp(dir("sitl/summary.csv"));
  const auto r0 = summary_row(summary, 0), r1 = summary_row(summary, 1);
  ASSERT_EQ(r0.size(), 11u) << summary;
  ASSERT_EQ(r1.size(), 11u) << summary;
  EXPECT_GT(std::stod(r0[4]) + std::stod(r1[4]), 0.5) << summary;
  EXPECT_TRUE(std::filesystem::exists(dir("sitl/trajectories.png"))) << run.out;

  // The leader's map: a .cmap file holding readings taken by both robots, with its fit time;
  // the follower has none.
  const std::string map_path = dir("sitl/robot-0/map-0.cmap");
  ASSERT_TRUE(std::filesystem::exists(map_path)) << log[0];
  EXPECT_FALSE(std::filesystem::exists(dir("sitl/robot-1/map-1.cmap")));
  auto map = estimation::CommMap::create(estimation::ModelConfig{});
  estimation::MapMeta meta;
  ASSERT_EQ(test::error_text(estimation::load_map_file(map_path, *map, meta)), "");
  EXPECT_EQ(meta.env, "office");
  EXPECT_GT(meta.fit_time_ms, 0.0);
  std::set<int> takers;
  for (const estimation::Reading& r : map->store().readings()) takers.insert(r.robot);
  EXPECT_EQ(takers, (std::set<int>{0, 1}));
  std::printf("two robots on the bench: %zu readings in the leader's map (fit %.1f ms); taken %llu + %llu, relayed in "
              "%llu + %llu, plans %llu, directives acked %llu, driven %s + %s m\n",
              map->store().readings().size(), meta.fit_time_ms,
              static_cast<unsigned long long>(counter(report[0], "readings taken").value_or(0)),
              static_cast<unsigned long long>(counter(report[1], "readings taken").value_or(0)),
              static_cast<unsigned long long>(counter(report[0], "relayed in").value_or(0)),
              static_cast<unsigned long long>(counter(report[1], "relayed in").value_or(0)),
              static_cast<unsigned long long>(counter(report[0], "plans").value_or(0)),
              static_cast<unsigned long long>(counter(report[0], "acked").value_or(0)), r0[4].c_str(), r1[4].c_str());
}

}  // namespace
}  // namespace commap
