// commap-sim's command line (CLI11, the conventions of tools/lib/cli.hpp).
#include "tools/commap-sim/options.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "hal/fake/realistic_signal.hpp"
#include "hal/fake/signal_params.hpp"
#include "planning/environments.hpp"
#include "tools/lib/cli.hpp"

namespace commap::sim {

const char* strategy_name(firmware::Strategy s) { return firmware::to_string(s); }

int rm_group(const SimOptions& o) {
  if (o.group > 0) return o.group;
  return o.robots <= 3 ? o.robots : (o.robots + 1) / 2;
}

const char* role_name(firmware::Role r) {
  switch (r) {
    case firmware::Role::kLeader: return "leader";
    case firmware::Role::kFollower: return "follower";
    case firmware::Role::kSolo: return "solo";
  }
  return "?";
}

std::optional<Kill> parse_kill(const std::string& text) {
  const auto at = text.find('@');
  if (at == std::string::npos || at == 0) return std::nullopt;
  const auto id = tools::parse_u64(text.substr(0, at));
  const auto minute = tools::parse_decimal(text.substr(at + 1));
  if (!id || !minute || *id > 63) return std::nullopt;
  return Kill{static_cast<int>(*id), *minute};
}

namespace {

// An unsigned decimal count in [lo, hi] (no sign, hex, blanks or fraction).
CLI::Validator count_in(int lo, int hi) {
  return CLI::Validator(
      [lo, hi](std::string& v) -> std::string {
        const auto n = tools::parse_u64(v);
        if (n && *n >= static_cast<std::uint64_t>(lo) && *n <= static_cast<std::uint64_t>(hi)) return "";
        return "must be a whole decimal number from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got '" +
               v + "'";
      },
      "INT in [" + std::to_string(lo) + " - " + std::to_string(hi) + "]");
}

// The shortest text that reads back as v, in %g's style: "%g" printed 600.0001 as 600 (so
// "--minutes: 600 is outside (0, 600]" contradicted the value given), and the shortest form of
// all printed 0.0009 as 9e-04.
std::string shortest(double v) {
  char b[32];
  for (int precision = 1; precision <= 17; ++precision) {
    const auto r = std::to_chars(b, b + sizeof b, v, std::chars_format::general, precision);
    const std::string text(b, r.ptr);
    if (std::strtod(text.c_str(), nullptr) == v) return text;
  }
  const auto r = std::to_chars(b, b + sizeof b, v);  // NaN, which reads back as no number
  return std::string(b, r.ptr);
}

}  // namespace

Status check_options(const SimOptions& o) {
  char buf[256];
  // Every refusal here is the command line's (exit 2).
  const auto usage = [](const char* m) { return Error{m, Error::Kind::kUsage}; };
  if (o.robots < 1 || o.robots > static_cast<int>(firmware::kMaxTeam)) {
    std::snprintf(buf, sizeof buf, "--robots: %d is outside 1..%zu", o.robots, firmware::kMaxTeam);
    return usage(buf);
  }
  if (o.strategy == firmware::Strategy::kPm && o.robots % 2 != 0) {
    std::snprintf(buf, sizeof buf, "--robots: PM pairs a leader with a follower, so it needs an even team; got %d",
                  o.robots);
    return usage(buf);
  }
  if (o.group != 0 && o.strategy != firmware::Strategy::kRm) return usage("--group: only with --strategy rm");
  if (o.strategy == firmware::Strategy::kRm && o.robots < 2) {
    std::snprintf(buf, sizeof buf, "--robots: RM groups a leader with followers, so it needs 2 or more; got %d", o.robots);
    return usage(buf);
  }
  if (o.strategy == firmware::Strategy::kRm && o.group > o.robots) {
    // Not quietly shrunk to the team: --group 5 with 4 robots would be an RM-4 mission named RM-5.
    std::snprintf(buf, sizeof buf, "--group: %d is more than the team's %d robots", o.group, o.robots);
    return usage(buf);
  }
  if (o.strategy == firmware::Strategy::kRm) {
    const int g = rm_group(o);
    const int groups = (o.robots + g - 1) / g, last = o.robots - (groups - 1) * g;
    if (g < 2 || g > static_cast<int>(firmware::kMaxRmFollowers) + 1) {
      std::snprintf(buf, sizeof buf, "--group: %d is outside 2..%zu (a leader and 1 to %zu followers)", g,
                    firmware::kMaxRmFollowers + 1, firmware::kMaxRmFollowers);
      return usage(buf);
    }
    if (groups > static_cast<int>(firmware::kMaxRmLeaders) || last < 2) {
      std::snprintf(buf, sizeof buf,
                    "--robots %d --group %d: RM needs 1 or 2 groups of at least 2 robots (the seed's at most 2 "
                    "leaders); that makes %d group(s), the last of %d",
                    o.robots, g, groups, last);
      return usage(buf);
    }
  }
  if (o.strategy == firmware::Strategy::kRand && o.robots < 2) {
    // A reading is the signal between two teammates: one robot alone never takes one, and the
    // mission ran to its end to say so.
    std::snprintf(buf, sizeof buf, "--robots: RAND measures the signal between teammates, so it needs 2 or more; got %d",
                  o.robots);
    return usage(buf);
  }
  if (o.strategy == firmware::Strategy::kGraph && o.robots < 2) {
    std::snprintf(buf, sizeof buf, "--robots: the graph strategy measures links between robots, so it needs 2 or more; got %d",
                  o.robots);
    return usage(buf);
  }
  if (!(o.graph_cell_m >= 0.5 && o.graph_cell_m <= 50.0)) {
    std::snprintf(buf, sizeof buf, "--graph-cell: %s m is outside 0.5..50", shortest(o.graph_cell_m).c_str());
    return usage(buf);
  }
  if (!(o.graph_range_m > 0.0 && o.graph_range_m <= 1000.0)) {
    std::snprintf(buf, sizeof buf, "--graph-range: %s m is outside (0, 1000]", shortest(o.graph_range_m).c_str());
    return usage(buf);
  }
  if (!(o.minutes >= kMinMinutes) || o.minutes > kMaxMinutes) {
    std::snprintf(buf, sizeof buf, "--minutes: %s is outside [%g, %g]", shortest(o.minutes).c_str(), kMinMinutes,
                  kMaxMinutes);
    return usage(buf);
  }
  if (!(o.loss >= 0.0 && o.loss <= 1.0)) {
    std::snprintf(buf, sizeof buf, "--loss: %s is not a fraction in [0, 1]", shortest(o.loss).c_str());
    return usage(buf);
  }
  if (!(o.pose_noise_m >= 0.0 && o.pose_noise_m <= 10.0)) {
    std::snprintf(buf, sizeof buf, "--pose-noise: %s m is outside [0, 10]", shortest(o.pose_noise_m).c_str());
    return usage(buf);
  }
  for (std::size_t i = 0; i < o.kills.size(); ++i) {
    const Kill& k = o.kills[i];
    if (k.robot < 0 || k.robot >= o.robots) {
      std::snprintf(buf, sizeof buf, "--kill %d@%g: there is no robot %d in a team of %d (ids 0..%d)", k.robot,
                    k.minute, k.robot, o.robots, o.robots - 1);
      return usage(buf);
    }
    if (!(k.minute >= 0.0) || k.minute > o.minutes) {
      std::snprintf(buf, sizeof buf, "--kill %d@%g: minute %g is outside the %g-minute mission", k.robot, k.minute,
                    k.minute, o.minutes);
      return usage(buf);
    }
    for (std::size_t j = 0; j < i; ++j)
      if (o.kills[j].robot == k.robot) {
        std::snprintf(buf, sizeof buf, "--kill: robot %d is killed twice", k.robot);
        return usage(buf);
      }
  }
  return Done{};
}

std::optional<int> parse_options(int argc, char** argv, SimOptions* out) {
  SimOptions& o = *out;
  CLI::App app{
      "commap-sim: N commap firmware instances in one process, each on a simulated board (Kobuki emulator, "
      "fake RSSI, a shared radio medium), in lockstep virtual time; writes metrics.csv, summary.json, "
      "map.cmap, metrics.png and map.png into --out.\nEnvironments: " +
      std::string(planning::kEnvironmentNames) + " or a ROS map .yaml. Signal: --signal PRESET (" +
      hal::fake::kTrueSignalPresetNames + ") or --signal key=value (keys: " + hal::fake::kSignalKeys +
      "; after --signal realistic also " + hal::fake::kRealisticKeys + ")."};
  std::string strategy = "pm", loss = "0", minutes = "30", pose_noise = "0", mean = "map";
  std::string group = std::to_string(o.group);
  std::string robots = std::to_string(o.robots), fit_evaluations = std::to_string(o.fit_evaluations);
  std::vector<std::string> kills;
  app.add_option("--env", o.env, "environment name or map .yaml")->capture_default_str();
  // Counts are taken as text too: CLI11's own integer parsing takes 0x4 and " 4".
  app.add_option("--robots", robots, "robots in the team (PM: an even number)")
      ->check(count_in(1, static_cast<int>(firmware::kMaxTeam)))
      ->capture_default_str();
  app.add_option("--strategy", strategy,
                 "pm (Pairwise Mapping), rm (Region Mapping), rand, or graph (seed 001's roadmap-graph plan)")
      ->check(CLI::IsMember({"pm", "rand", "rm", "graph"}))
      ->capture_default_str();
  app.add_option("--group", group,
                 "RM: robots per group, a leader and group - 1 followers (0: the whole team up to 3 robots, else two "
                 "groups of half the team)")
      ->check(count_in(0, static_cast<int>(firmware::kMaxTeam)))
      ->capture_default_str();
  // Numbers are taken as text and checked with the strict parsers (no nan, inf or hex).
  app.add_option("--minutes", minutes,
                 "mission length in minutes, 0.001 (one 20 ms period of the robots' loop, rounded up) to 600")
      ->check(tools::finite_decimal())
      ->capture_default_str();
  app.add_option("--seed", o.seed, "random seed (unsigned decimal, below 2^64)")
      ->check(tools::u64_decimal())
      ->capture_default_str();
  app.add_option("--signal", o.signal_settings, "signal preset name or key=value (repeatable), e.g. 20m");
  app.add_option("--signal-file", o.signal_file, "TOML file with a [signal] table")->check(tools::file_name());
  app.add_option("--loss", loss, "fraction of datagrams lost, 0 to 1")
      ->check(tools::finite_decimal())
      ->capture_default_str();
  app.add_option("--kill", kills, "stop robot ID at minute MIN (ID@MIN, repeatable)")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            return parse_kill(v) ? std::string() : "must be ID@MIN (a robot id and finite minutes), got '" + v + "'";
          },
          "ID@MIN"));
  app.add_option("--pose-noise", pose_noise,
                 "metres: robots get an external pose (the true pose plus this Gaussian noise) instead of dead "
                 "reckoning")
      ->check(tools::finite_decimal())
      ->capture_default_str();
  app.add_option("--out", o.out_dir, "folder of the outputs")->capture_default_str();
  app.add_option("--fit-evaluations", fit_evaluations, "evaluations of each refit of the team's merged map")
      ->check(count_in(1, 1000))
      ->capture_default_str();
  app.add_option("--mean", mean, "the GPs' prior mean (the leaders' and the merged map's): map (path loss and walls), pathloss or constant (the seed's)")
      ->check(CLI::IsMember({"map", "pathloss", "constant"}))
      ->capture_default_str();
  std::string graph_cell = "8", graph_range = "10";
  app.add_option("--graph-cell", graph_cell, "graph strategy: square size of the roadmap, metres")
      ->check(tools::finite_decimal())
      ->capture_default_str();
  app.add_option("--graph-range", graph_range, "graph strategy: links between roadmap nodes within this many metres")
      ->check(tools::finite_decimal())
      ->capture_default_str();
  app.add_flag("--timing-report", o.timing_report, "print every node's timing report at the end");
  app.add_flag("--quiet", o.quiet, "no progress lines");
  app.add_flag("--check", o.check_only,
               "check the options, the map and the signal as a run would, then exit (0: it would run) without running "
               "or writing anything");
  app.footer(
      "Exit status: 0; 1 for bad input or an output that cannot be written; 2 for bad usage; 130 (Ctrl-C) or 143 "
      "(SIGTERM): stopped, nothing written. --out holds a whole set of outputs (summary.json last) or none. "
      "See tools/README.md, \"commap-sim\".");
  if (const auto stop = tools::parse_cli(app, argc, argv)) return *stop;
  o.robots = static_cast<int>(*tools::parse_u64(robots));
  o.fit_evaluations = static_cast<int>(*tools::parse_u64(fit_evaluations));
  o.strategy = strategy == "rand"    ? firmware::Strategy::kRand
               : strategy == "rm"    ? firmware::Strategy::kRm
               : strategy == "graph" ? firmware::Strategy::kGraph
                                     : firmware::Strategy::kPm;
  // As --group is refused without rm: a roadmap setting for a strategy that has no roadmap is a
  // mistake the user should hear of, not a flag silently ignored.
  for (const char* f : {"--graph-cell", "--graph-range"})
    if (app.count(f) > 0 && strategy != "graph") {
      std::fprintf(stderr, "commap-sim: %s: only with --strategy graph\n", f);
      return tools::kExitUsage;
    }
  o.group = static_cast<int>(*tools::parse_u64(group));
  o.graph_cell_m = *tools::parse_decimal(graph_cell);
  o.graph_range_m = *tools::parse_decimal(graph_range);
  o.minutes = *tools::parse_decimal(minutes);
  o.loss = *tools::parse_decimal(loss);
  o.pose_noise_m = *tools::parse_decimal(pose_noise);
  o.mean = mean == "constant"   ? estimation::MeanKind::kConstant
           : mean == "pathloss" ? estimation::MeanKind::kPathLoss
                                : estimation::MeanKind::kMapAware;
  o.kills.clear();
  for (const std::string& k : kills) o.kills.push_back(*parse_kill(k));
  if (const Status s = check_options(o); !s) {
    std::fprintf(stderr, "commap-sim: %s\n", s.error().message.c_str());
    return tools::exit_status(s.error());
  }
  return std::nullopt;
}

Status prepare_out_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (dir.empty()) return Error{"--out: empty folder name", Error::Kind::kUsage};
  const auto st = fs::status(dir, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) return Error{"--out " + dir + ": exists and is not a folder"};
  } else {
    // A dangling symbolic link names the folder to make, as a single output's link names the
    // file to make (common/file_io.hpp); mkdir on the link itself said "File exists".
    const auto target = dangling_link_target(dir);
    if (!target) return Error{"--out " + target.error().message};
    fs::create_directories(target.value(), ec);
    if (ec && target.value() != dir)
      return Error{"--out " + dir + ": cannot create " + target.value() + ", the folder the symbolic link names: " + ec.message()};
    if (ec) return Error{"--out " + dir + ": cannot create the folder: " + ec.message()};
  }
  // A file of one byte in it, removed at once: permissions, a read-only or a full file system.
  std::string probe = dir + "/.commap-sim-probe.XXXXXX";
  const int fd = ::mkstemp(probe.data());
  if (fd < 0) return Error{"--out " + dir + ": cannot write a file there: " + std::strerror(errno)};
  const bool wrote = ::write(fd, "x", 1) == 1;
  const int write_errno = errno;
  ::close(fd);
  ::unlink(probe.c_str());
  if (!wrote) return Error{"--out " + dir + ": cannot write a file there: " + std::strerror(write_errno)};
  return Done{};
}

Status out_dir_overwrites_input(const std::string& dir, const std::vector<std::string>& inputs) {
  for (const char* name : kOutputNames) {
    const std::string out = dir + "/" + name;
    for (const std::string& in : inputs)
      if (!in.empty() && same_file(out, in))
        return Error{"--out " + dir + ": its " + name + " would overwrite the input " + in + "; choose another folder"};
  }
  return Done{};
}

void remove_outputs(const std::string& dir) {
  for (const char* name : kOutputNames) ::unlink((dir + "/" + name).c_str());
}

std::string staging_dir(const std::string& dir) { return dir + "/.commap-sim-new"; }

Status publish_outputs(const std::string& dir) {
  const std::string stage = staging_dir(dir);
  // The old summary.json goes first, so that no reader takes a half-published set for whole;
  // through a link, the file it names (the link stays, and the new one is written through it).
  const std::string summary = written_path(dir + "/summary.json");
  if (struct stat st {}; ::lstat(summary.c_str(), &st) == 0 && S_ISREG(st.st_mode)) ::unlink(summary.c_str());
  for (const char* name : kOutputNames) {  // summary.json is the last name
    // An output that is a symbolic link is written through, as every single output is.
    if (Status s = move_into_place(stage + "/" + name, dir + "/" + name); !s) {
      discard_staged(dir);
      return s;
    }
  }
  ::rmdir(stage.c_str());
  return Done{};
}

void discard_staged(const std::string& dir) {
  remove_outputs(staging_dir(dir));
  ::rmdir(staging_dir(dir).c_str());
}

}  // namespace commap::sim
