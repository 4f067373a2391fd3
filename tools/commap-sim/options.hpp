// commap-sim's settings and its command line: every flag, its default, and the checks that
// need more than one flag (a --kill names a robot of the team, within the mission). Parsing is
// separate from running so the tests can check every refusal without the linked program.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "estimation/types.hpp"
#include "firmware/mission/config.hpp"

namespace commap::sim {

struct Kill {
  int robot = 0;
  double minute = 0.0;
};

struct SimOptions {
  std::string env = "office";
  int robots = 4;
  firmware::Strategy strategy = firmware::Strategy::kPm;
  int group = 0;                             // RM: robots per group (a leader and group - 1 followers); 0: rm_group()
  double minutes = 30.0;
  std::uint64_t seed = 1;
  std::string signal_file;                   // --signal-file: a TOML [signal] table
  std::vector<std::string> signal_settings;  // --signal: a preset name or key=value, in order
  double loss = 0.0;                         // fraction of datagrams lost, per receiver
  std::vector<Kill> kills;                   // --kill ID@MIN
  double pose_noise_m = 0.0;                 // > 0: an external pose source with this sigma
  std::string out_dir = "out/sim";
  bool timing_report = false;
  bool quiet = false;
  // --check: the command line, the map and the signal checked as a run checks them, then exit
  // 0 without running or writing anything (commap-experiment plan asks it of every mission).
  bool check_only = false;
  int fit_evaluations = 12;                  // the merged map's refit budget (evaluations)
  int first_fit_evaluations = 40;            // its first, cold fit
  // The GPs' prior mean: the leaders' maps and the merged map. The map-aware mean has the
  // simulated signal's own form, so it learns the truth from few readings; the constant mean is
  // the seed's ("our GPs have a constant mean function"), so its experiments are rerun with it.
  estimation::MeanKind mean = estimation::MeanKind::kMapAware;
  // --strategy graph (seed 001): the roadmap's squares and the links' range (graph_routes.hpp).
  double graph_cell_m = 8.0;
  double graph_range_m = 10.0;
};

// RM's groups: --group, or by default the whole team when it has up to 3 robots, else two groups
// of ceil(robots / 2) (4 robots: RM-2, 6 robots: RM-3, as in the seed's section IV).
int rm_group(const SimOptions& o);
// RM: the leader of robot i (robots 0, g, 2g, ... lead the consecutive groups of g).
inline int rm_leader_of(int robot, int group) { return robot / group * group; }

// "pm" / "rand" / "rm" and "leader" / "follower" / "solo", as the flags and summary.json spell them.
const char* strategy_name(firmware::Strategy s);
const char* role_name(firmware::Role r);

// Longest mission the simulator sizes itself for (its buffers are sized from --minutes).
inline constexpr double kMaxMinutes = 600.0;
// Shortest mission, 0.001 minutes (60 ms): one period of the robots' 20 ms loop
// (firmware/loop/scheduler.hpp, 50 Hz), rounded up to a number that prints as typed. Anything
// shorter is no mission (1e-300 is a mistyped value): refused up front, as 0 is, instead of
// running the 10 s final merge only to report that the team took no readings.
inline constexpr double kMinMinutes = firmware::kMinMissionMinutes;  // the robot config's own bound

// "ID@MIN" with ID a decimal robot id and MIN finite minutes; nullopt when malformed.
std::optional<Kill> parse_kill(const std::string& text);

// Parses argv into *out. Returns nullopt when the program should go on, else the exit code
// (0 after --help; 2 for bad usage, with the message printed on stderr).
std::optional<int> parse_options(int argc, char** argv, SimOptions* out);

// The checks between flags (parse_options runs them too): Done, or an Error of kind kUsage
// naming the flag and what is wrong.
Status check_options(const SimOptions& o);

// The files a run writes into --out, summary.json last: its presence says the run finished.
inline constexpr std::array<const char*, 6> kOutputNames = {"metrics.csv", "trajectories.csv", "map.cmap", "metrics.png", "map.png",
                                                            "summary.json"};

// --out must be a folder or not exist yet, and writable; else what is wrong (exit 1: an
// output that cannot be written). Creates the folder and tries a file in it, so that a
// read-only or full folder fails before the mission runs, not after.
Status prepare_out_dir(const std::string& dir);

// An Error when an output in `dir` would be one of `inputs` (the map's YAML or image, the
// signal file; however spelt), naming both.
Status out_dir_overwrites_input(const std::string& dir, const std::vector<std::string>& inputs);

// Removes kOutputNames from `dir` (those that exist).
void remove_outputs(const std::string& dir);

// A run writes its set into staging_dir(dir) first and publishes it whole: an interrupted or
// failed run (or one with no readings, or a full disk) leaves an earlier set in `dir` as it was.
std::string staging_dir(const std::string& dir);
// Moves the staged set into `dir`: the old summary.json goes first and the new one comes last,
// so `dir` never holds a mix that looks complete. Else an Error naming what failed.
Status publish_outputs(const std::string& dir);
// Removes the staged files and the staging folder.
void discard_staged(const std::string& dir);

}  // namespace commap::sim
