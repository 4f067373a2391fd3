// commap-sitl's command line (tools/commap-sitl/options.hpp).
#include "tools/commap-sitl/options.hpp"

#include <cstdio>

#include "planning/environments.hpp"
#include "tools/lib/cli.hpp"

namespace commap::sitl {

namespace {

CLI::Validator at_minute() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        return sim::parse_kill(v) ? std::string() : "must be ID@MIN (a robot id and finite minutes), got '" + v + "'";
      },
      "ID@MIN");
}

}  // namespace

std::optional<int> parse_options(int argc, char** argv, SitlOptions* out) {
  SitlOptions& o = *out;
  sim::SimOptions& t = o.team;
  t.minutes = 3.0;
  CLI::App app{
      "commap-sitl: the bench before the robot. Runs N real `commap` processes on this machine over loopback UDP "
      "(multicast for more than 2), each against a Kobuki emulator on a pseudo-terminal that drives the simulated "
      "world, each fed the world's signal (wifi.rssi = \"feed:PORT\"), in real time. Writes --out/robot-ID/ "
      "(robot.toml, log.txt, the robot's report, readings and a leader's map) and --out/trajectories.png. "
      "Environments: " + std::string(planning::kEnvironmentNames) + " or a ROS map .yaml."};
  std::string strategy = "pm", minutes = "3", robots = "4", watchdog = "1", progress = "10";
  std::vector<std::string> kills, stops, conts, forged, reports;
  app.add_option("--robots", robots, "robots in the team (PM: an even number)")->capture_default_str();
  app.add_option("--strategy", strategy, "pm, rm or rand")
      ->check(CLI::IsMember({"pm", "rand", "rm"}))
      ->capture_default_str();
  app.add_option("--minutes", minutes,
                 "mission length in minutes (real time; 0.001 to 600, as commap-sim), then 10 s of final merge")
      ->check(tools::finite_decimal())
      ->capture_default_str();
  app.add_option("--env", t.env, "environment name or map .yaml")->capture_default_str();
  app.add_option("--seed", t.seed, "random seed (starts, missions, signal noise)")->check(tools::u64_decimal())->capture_default_str();
  app.add_option("--signal", t.signal_settings, "signal preset name or key=value (repeatable), as commap-sim");
  app.add_option("--signal-file", t.signal_file, "TOML file with a [signal] table")->check(tools::file_name());
  app.add_option("--out", o.out_dir, "folder of the outputs")->capture_default_str();
  app.add_option("--commap", o.commap, "the robot binary (default: commap next to commap-sitl)")->check(tools::file_name());
  app.add_option("--kill", kills, "kill -9 robot ID at minute MIN (repeatable)")->check(at_minute());
  app.add_option("--sigstop", stops, "SIGSTOP robot ID at minute MIN: a hung process, for the watchdog")->check(at_minute());
  app.add_option("--sigcont", conts, "SIGCONT robot ID at minute MIN (with --watchdog 0: the process lives on)")
      ->check(at_minute());
  app.add_option("--forge", forged, "send robot ID one forged datagram at minute MIN")->check(at_minute());
  app.add_option("--report-at", reports, "SIGUSR1 (the timing report) to every robot at minute MIN")
      ->check(tools::finite_decimal());
  app.add_option("--watchdog", watchdog, "seconds: the unit's WatchdogSec (0: none)")
      ->check(tools::finite_decimal())
      ->capture_default_str();
  bool no_helper = false;
  app.add_flag("--no-stop-helper", no_helper, "do not run `commap --stop-base` after a robot process ends (shows the hazard)");
  app.add_option("--progress", progress, "seconds between progress lines")->check(tools::finite_decimal())->capture_default_str();
  app.add_flag("--quiet", o.quiet, "no progress lines");
  app.add_option("--fifo-priority", o.fifo_priority,
                 "1..99: each robot's loop thread at SCHED_FIFO (realtime.fifo_priority; needs root or CAP_SYS_NICE, "
                 "else each robot logs the refusal and runs without it); 0: the normal scheduler")
      ->check(tools::whole_in(0, 99))  // CLI11's Range said "Value 1.5 not in range 0 to 99"
      ->capture_default_str();
  app.footer(
      "Exit status: 0 every robot ran and ended as expected (a robot killed on purpose may end by its signal); 1 a "
      "robot failed, a run timed out or an output could not be written; 2 bad usage; 130 or 143: stopped by SIGINT or "
      "SIGTERM (passed on to the robots, which write their outputs). See tools/README.md, "
      "\"commap-sitl\".");
  if (const auto stop = tools::parse_cli(app, argc, argv)) return *stop;
  const auto n = tools::parse_u64(robots);
  if (!n || *n < 1 || *n > firmware::kMaxTeam) {
    std::fprintf(stderr, "commap-sitl: --robots: %s is outside 1..%zu\n", robots.c_str(), firmware::kMaxTeam);
    return tools::kExitUsage;
  }
  t.robots = static_cast<int>(*n);
  t.strategy = strategy == "rand" ? firmware::Strategy::kRand
               : strategy == "rm" ? firmware::Strategy::kRm
                                  : firmware::Strategy::kPm;
  t.minutes = *tools::parse_decimal(minutes);
  o.watchdog_s = *tools::parse_decimal(watchdog);
  o.progress_s = *tools::parse_decimal(progress);
  o.stop_helper = !no_helper;
  for (const auto& [texts, into] : {std::pair{&kills, &o.kills}, std::pair{&stops, &o.sigstops}, std::pair{&conts, &o.sigconts}, std::pair{&forged, &o.forged}})
    for (const std::string& k : *texts) into->push_back(*sim::parse_kill(k));
  for (const std::string& r : reports) o.reports_at.push_back(*tools::parse_decimal(r));
  // commap-sim's checks of the team and the mission length.
  if (const Status s = sim::check_options(t); !s) {
    std::fprintf(stderr, "commap-sitl: %s\n", s.error().message.c_str());
    return tools::exit_status(s.error());
  }
  if (!(o.watchdog_s == 0.0 || (o.watchdog_s >= 0.1 && o.watchdog_s <= 60.0))) {
    std::fprintf(stderr, "commap-sitl: --watchdog: %g s is neither 0 nor within 0.1..60\n", o.watchdog_s);
    return tools::kExitUsage;
  }
  if (!(o.progress_s > 0.0)) {
    std::fprintf(stderr, "commap-sitl: --progress: %g s must be above 0\n", o.progress_s);
    return tools::kExitUsage;
  }
  // Named by its flag and saying which half is wrong: "robot 5 at minute 1: not a robot of the 4
  // or not within ..." left the user to find which of four flags and which of two reasons.
  for (const auto& [flag, list] : {std::pair{"--kill", &o.kills}, std::pair{"--sigstop", &o.sigstops},
                                   std::pair{"--sigcont", &o.sigconts}, std::pair{"--forge", &o.forged}})
    for (const sim::Kill& k : *list) {
      if (k.robot >= t.robots) {
        std::fprintf(stderr, "commap-sitl: %s %d@%g: there is no robot %d in a team of %d (ids 0..%d)\n", flag, k.robot,
                     k.minute, k.robot, t.robots, t.robots - 1);
        return tools::kExitUsage;
      }
      if (!(k.minute >= 0.0 && k.minute <= t.minutes)) {
        std::fprintf(stderr, "commap-sitl: %s %d@%g: minute %g is outside the %g-minute mission\n", flag, k.robot, k.minute,
                     k.minute, t.minutes);
        return tools::kExitUsage;
      }
    }
  for (const double m : o.reports_at)
    if (!(m >= 0.0 && m <= t.minutes)) {
      std::fprintf(stderr, "commap-sitl: --report-at: minute %g is not within the %g-minute mission\n", m, t.minutes);
      return tools::kExitUsage;
    }
  return std::nullopt;
}

}  // namespace commap::sitl
