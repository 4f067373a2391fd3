// commap-world: look at an environment and the simulated signal in it (info, render), draw
// simulated readings (sample), and regenerate the shipped environments (generate).
#include <CLI/CLI.hpp>

#include "planning/environments.hpp"
#include "hal/fake/realistic_signal.hpp"
#include "hal/fake/signal_params.hpp"
#include "tools/commap-world/world.hpp"
#include "tools/lib/cli.hpp"

int main(int argc, char** argv) {
  using commap::world::Common;
  CLI::App app{
      "commap-world: the world model of commap -- environments, geometry and the simulated WiFi signal.\n"
      "Environments: office, cluttered (shipped in planning/envs), willow, grass (../shared/maps), or a "
      "ROS map .yaml.\nSignal model: S(d) = P_d0 - 10 P_l log10(d/d0) - W_f min(C, N_w), paper defaults; change "
      "with --signal-file FILE ([signal] table) or --signal key=value (keys: " +
      std::string(commap::hal::fake::kSignalKeys) +
      ").\nThe realistic test signal (per-piece wall losses, correlated shadowing, 2 dB noise): --signal realistic, refined "
      "by --signal key=value after it (keys: " + std::string(commap::hal::fake::kRealisticKeys) + ")."};
  app.require_subcommand(1);
  Common c;
  auto add_common = [&c](CLI::App* sub) {
    sub->add_option("--env", c.env, "environment name or map .yaml")->capture_default_str();
    // Checked when read, so that a bad file is bad input (exit 1) named by the loader.
    sub->add_option("--signal-file", c.signal_file, "TOML file with a [signal] table")->check(commap::tools::file_name());
    sub->add_option("--signal", c.signal_settings, "signal parameter key=value or a preset name (repeatable), e.g. preset=20m, realistic");
    // Checked as text first: CLI11 alone turns -1 or 99999999999999999999999 into 2^64 - 1.
    sub->add_option("--seed", c.seed, "random seed (unsigned decimal, below 2^64)")
        ->check(commap::tools::u64_decimal())
        ->capture_default_str();
  };

  int pairs = 2000;
  auto* info = app.add_subcommand("info", "size, resolution, free area, components and wall statistics");
  add_common(info);
  info->add_option("--pairs", pairs, "random free pairs for the wall statistics")
      ->check(commap::tools::whole_in(1, 10000000))
      ->capture_default_str();

  std::string source, out;
  int tx_robot = -1, scale = 0;
  auto* render = app.add_subcommand("render", "draw the map; with --source, the mean signal from it to every free cell");
  add_common(render);
  auto* source_opt = render->add_option("--source", source, "x,y of the transmitter in metres (map frame)");
  // Without --source there is no signal to offset: --tx-robot was silently ignored.
  render->add_option("--tx-robot", tx_robot, "with --source: robot id whose transmit offset applies (default none)")
      ->check(commap::tools::whole_in(-1, commap::hal::fake::kMaxSignalRobots - 1))
      ->needs(source_opt);
  render->add_option("--scale", scale, "pixels per cell (default: fit about 1000 pixels)")->check(commap::tools::whole_in(0, 16));
  render->add_option("-o,--out", out, "PNG file to write")->required()->check(commap::tools::file_name());

  int readings = 1000, robots = 1;
  std::string sample_out;
  auto* sample = app.add_subcommand("sample", "simulated noisy readings between random free pairs within R_c, as CSV");
  add_common(sample);
  sample->add_option("--pairs", readings, "readings to write (pairs below the cutoff give none and are skipped)")
      ->check(commap::tools::whole_in(1, 100000000))
      ->capture_default_str();
  sample->add_option("--robots", robots, "robots whose transmit offsets are drawn from (robot ids 0..K-1)")
      ->check(commap::tools::whole_in(1, commap::hal::fake::kMaxSignalRobots))
      ->capture_default_str();
  bool sample_truth = false, truth_pairs = false, sample_walls = false;
  sample->add_flag("--truth", sample_truth, "add a column truth_dbm: the noiseless mean each reading scatters around");
  sample->add_flag("--truth-pairs", truth_pairs,
                   "write test pairs instead of readings: every pair drawn (also below the cutoff) with its truth_dbm, "
                   "for commap-map score")
      ->excludes("--truth");
  sample->add_flag("--walls", sample_walls,
                   "add a last column walls: the pair's wall count on the map (what the map-aware mean sees), for models "
                   "fitted outside commap (commap-map reads only the columns it knows by name)");
  sample->add_option("-o,--out", sample_out, "CSV file to write")->required()->check(commap::tools::file_name());
  std::string sample_censored;
  sample->add_option("--censored", sample_censored,
                     "also write the pairs whose poll got no reply (the noisy signal below the cutoff) as censored readings "
                     "(rssi_dbm = the cutoff), for commap-map fit --censored")
      ->excludes("--truth-pairs")
      ->check(commap::tools::file_name());

  std::string gen_env, gen_out;
  auto* generate = app.add_subcommand("generate", "write a generated environment (office, cluttered) as ROS map files");
  generate->add_option("--env", gen_env, "office or cluttered")->required();
  generate->add_option("-o,--out", gen_out, "YAML file to write (the .pgm goes next to it)")->required()->check(commap::tools::file_name());

  if (const auto stop = commap::tools::parse_cli(app, argc, argv)) return *stop;
  if (info->parsed()) return commap::tools::finish_stdout("commap-world", commap::world::run_info(c, pairs));
  if (render->parsed()) return commap::tools::finish_stdout("commap-world", commap::world::run_render(c, source, tx_robot, scale, out));
  if (sample->parsed()) return commap::tools::finish_stdout("commap-world", commap::world::run_sample(c, readings, robots,
      truth_pairs ? commap::world::SampleTruth::kPairsOnly : (sample_truth ? commap::world::SampleTruth::kColumn : commap::world::SampleTruth::kNone), sample_walls, sample_out, sample_censored));
  if (generate->parsed()) return commap::tools::finish_stdout("commap-world", commap::world::run_generate(gen_env, gen_out));
  return commap::tools::kExitUsage;
}
