// commap-map: fit a communication map from readings, predict with it, render it, describe it.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "common/physical_limits.hpp"
#include "tools/commap-map/map_tool.hpp"
#include "tools/lib/cli.hpp"

int main(int argc, char** argv) {
  CLI::App app{"commap-map: the communication map (sparse GP over location pairs) -- fit, predict, score, render, info, readings, serve.\n"
               "CSV files: header x_src,y_src,x_dst,y_dst,rssi_dbm (metres, map frame; dBm at the receiver)."};
  app.require_subcommand(1);

  std::string data, mean, kernel = "reciprocal", env, out;
  int inducing = 128, inducing_steps = commap::estimation::ModelConfig{}.inducing_steps, budget_ms = 5000;
  bool no_readings = false;
  auto* fit = app.add_subcommand("fit", "fit a map (.cmap) to readings");
  // The limits the reader checks (common/physical_limits.hpp), so a user learns them before a refusal.
  char data_help[160];
  std::snprintf(data_help, sizeof data_help,
                "readings CSV: x_src,y_src,x_dst,y_dst in metres (|x|, |y| <= %g), rssi_dbm from %g to %g; optional robot,seq",
                commap::kMaxCoordM, commap::kMinRssiDbm, commap::kMaxRssiDbm);
  fit->add_option("--data", data, data_help)->required()->check(commap::tools::file_name());
  fit->add_option("--mean", mean, "prior mean: constant, pathloss or map (default map; pathloss without --env)")
      ->check(CLI::IsMember({"constant", "pathloss", "map"}));
  fit->add_option("--kernel", kernel,
                  "isotropic, ard (separate source/destination lengthscales) or reciprocal (isotropic, and f(a, b) = f(b, a))")
      ->check(CLI::IsMember({"isotropic", "ard", "reciprocal"}))->capture_default_str();
  fit->add_option("--env", env, "environment (office, cluttered, willow, grass or map .yaml): walls and bounds");
  fit->add_option("--inducing", inducing, "inducing pairs M")->check(commap::tools::whole_in(1, 256))->capture_default_str();
  fit->add_option("--inducing-steps", inducing_steps, "Adam steps on the inducing pairs against the bound (0: k-means only)")
      ->check(commap::tools::whole_in(0, 10000))->capture_default_str();
  fit->add_option("--budget-ms", budget_ms, "time budget of the hyperparameter search")->check(commap::tools::whole_in(1, 3600000))->capture_default_str();
  fit->add_flag("--no-readings", no_readings, "do not store the readings in the file");
  fit->add_option("-o,--out", out, ".cmap file to write")->required()->check(commap::tools::file_name());
  std::string censored;
  fit->add_option("--censored", censored,
                  "censored readings CSV (the readings' columns; rssi_dbm = the cutoff a poll without a reply fell below)")
      ->check(commap::tools::file_name());

  std::string cmap, pairs, penv;
  bool with_noise = false;
  auto* predict = app.add_subcommand("predict", "mean_dbm,std_db for each pair of a CSV, in order, on stdout");
  predict->add_option("map", cmap, ".cmap file")->required()->check(commap::tools::file_name());
  predict->add_option("--pairs", pairs, "CSV whose first four columns are x_src,y_src,x_dst,y_dst")->required()->check(commap::tools::file_name());
  predict->add_option("--env", penv, "environment for wall counts (default: the one the map was fitted on)");
  predict->add_flag("--with-noise", with_noise, "std of a new reading (adds the noise) instead of the signal's");
  bool full_precision = false;
  predict->add_flag("--full-precision", full_precision, "print every digit (%.17g, round-trips a double) instead of 3 decimals");

  std::string rmap, renv, source, rout;
  int scale = 0;
  auto* render = app.add_subcommand("render", "PNG heat maps of predicted mean and std from one source");
  render->add_option("map", rmap, ".cmap file")->required()->check(commap::tools::file_name());
  render->add_option("--env", renv, "environment to draw on")->required();
  render->add_option("--source", source, "x,y of the source in metres")->required();
  render->add_option("--scale", scale, "pixels per cell (default: about 1000 pixels wide)")->check(commap::tools::whole_in(0, 16));
  render->add_option("-o,--out", rout, "PNG file to write")->required()->check(commap::tools::file_name());
  std::string values;
  render->add_option("--values", values, "also write the drawn values as CSV: col,row,x,y,walls,mean_dbm,std_db per free cell")->check(commap::tools::file_name());

  std::string dmap;
  bool dcensored = false;
  auto* readings = app.add_subcommand("readings", "the readings a .cmap holds, as readings CSV with their ids, on stdout");
  readings->add_option("map", dmap, ".cmap file")->required()->check(commap::tools::file_name());
  readings->add_flag("--censored", dcensored, "the censored readings instead (rssi_dbm: the cutoff they fell below)");

  std::string vmap, venv;
  auto* serve = app.add_subcommand("serve", "hold the map and answer framed binary queries on stdin/stdout (tools/README.md)");
  serve->add_option("map", vmap, ".cmap file")->required()->check(commap::tools::file_name());
  serve->add_option("--env", venv, "environment for wall counts and the grid (default: the one the map was fitted on)");

  std::string smap, sdata, senv;
  double threshold = -93.0;
  bool all_pairs = false;
  auto* score = app.add_subcommand("score", "calibration against a CSV with a truth_dbm column: RMSE, std, coverage, MLPD, Brier");
  score->add_option("map", smap, ".cmap file")->required()->check(commap::tools::file_name());
  score->add_option("--data", sdata, "CSV: x_src,y_src,x_dst,y_dst first, a truth_dbm column (commap-world sample --truth-pairs)")
      ->required()
      ->check(commap::tools::file_name());
  score->add_option("--env", senv, "environment for wall counts (default: the one the map was fitted on)");
  score->add_option("--threshold", threshold, "link threshold (dBm): a link is the signal at or above it both ways")
      ->check(commap::tools::finite_decimal())
      ->check(commap::tools::decimal_in(-200.0, 50.0))
      ->capture_default_str();
  score->add_flag("--all-pairs", all_pairs, "RMSE, std, coverage and MLPD over all pairs, not only those with a link");

  std::string imap;
  auto* info = app.add_subcommand("info", "parameters, counts and fit time of a .cmap");
  info->add_option("map", imap, ".cmap file")->required()->check(commap::tools::file_name());

  if (const auto stop = commap::tools::parse_cli(app, argc, argv)) return *stop;  // bad options: 2, as tools/README.md says
  using namespace commap::map_tool;
  if (fit->parsed()) return commap::tools::finish_stdout("commap-map", run_fit(data, mean, kernel, env, inducing, inducing_steps, budget_ms, no_readings, out, censored));
  if (predict->parsed()) return commap::tools::finish_stdout("commap-map", run_predict(cmap, pairs, penv, with_noise, full_precision));
  if (render->parsed()) return commap::tools::finish_stdout("commap-map", run_render(rmap, renv, source, scale, rout, values));
  if (score->parsed()) return commap::tools::finish_stdout("commap-map", run_score(smap, sdata, senv, threshold, all_pairs));
  if (serve->parsed()) return run_serve(vmap, venv);
  if (readings->parsed()) return commap::tools::finish_stdout("commap-map", run_readings(dmap, dcensored));
  if (info->parsed()) return commap::tools::finish_stdout("commap-map", run_info(imap));
  return commap::tools::kExitUsage;
}
