// commap-map: the pieces its subcommands share (environment loading with wall counts and bounds,
// reading CSV files into pairs, error reporting). See tools/README.md, "commap-map".
#pragma once

#include <cstdio>
#include <initializer_list>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "estimation/comm_map.hpp"
#include "estimation/map_file.hpp"
#include "tools/lib/readings_csv.hpp"
#include "firmware/readings/wall_piece_lookup.hpp"
#include "planning/map_loader.hpp"

namespace commap::map_tool {

struct Env {
  std::string name;              // as given
  std::string yaml;              // the file it resolved to
  planning::LoadedMap map;
  double bounds[4] = {0, 0, 0, 0};  // xmin, ymin, xmax, ymax
};

// Loads an environment (name or .yaml), or an Error naming it ("--env NAME: ...", printed after
// "commap-map: "): Kind::kUsage for an unknown name, else for a bad or missing file.
Result<Env> load_env(const std::string& name_or_path);

// Refuses (printing why, true) an -o that is one of `inputs`, or the YAML or image of `env`.
// `flag` names the output in the message (-o, --values).
bool output_is_an_input(const std::string& out, std::initializer_list<std::string> inputs, const Env* env,
                        const char* flag = "-o");

// Warnings on stderr, the work goes on: `env` is not the environment the map was fitted on
// (another file, or other bounds).
void warn_if_other_env(const std::string& cmap, const estimation::MapMeta& meta, const Env& env);
// ... pairs lie far (more than two lengthscales) outside the region of the map's inducing pairs
// and of its recorded bounds, where a prediction is only the prior mean.
void warn_far_pairs(const std::string& what, const estimation::CommMap& map, const estimation::MapMeta& meta,
                    std::span<const estimation::LocationPair> pairs);

// The largest CSV file read: a million rows of readings or pairs (a full reading store is
// 32768 rows); /dev/zero or a huge file is refused at this size instead of exhausting memory.
inline constexpr std::size_t kMaxCsvBytes = std::size_t{64} << 20;

// Reads and parses a CSV file. Prints every error (at most 20, with the total) naming the file
// and returns nullopt if there was any.
std::optional<tools::CsvParse> read_csv(const std::string& path, tools::CsvKind kind);

// Rejects rows with a position outside [xmin, xmax] x [ymin, ymax] (printing each with its
// line); true if all are inside.
bool check_bounds(const std::string& path, const std::vector<tools::CsvRow>& rows, const double bounds[4]);

// Sets walls on every row from the environment's grid.
void count_walls(const Env& env, std::vector<tools::CsvRow>& rows);

// Loads a .cmap into a freshly created map; prints the error and returns nullptr on failure.
std::unique_ptr<estimation::CommMap> load_cmap(const std::string& path, estimation::MapMeta& meta);

std::optional<estimation::MeanKind> parse_mean(const std::string& s);

// A fitted map and the environment its pairs' walls are counted in (the --env given, else the
// map's own; none for a mean that counts no walls), as predict and score need them.
struct FittedMap {
  estimation::MapMeta meta;
  std::optional<Env> env;
  // The environment's wall pieces, which a map-aware map learns offsets for (declared before
  // the map, so destroyed after it: the map keeps a pointer).
  std::unique_ptr<firmware::GridWallPieces> pieces;
  std::unique_ptr<estimation::CommMap> map;
};

// Gives a map-aware `map` the wall pieces of `env` (estimation/README.md, "Wall pieces"), which
// rebuilds its offsets and local correction when it is fitted; returns the lookup, which must
// outlive the map's use of it (nullptr for another mean: nothing changes).
std::unique_ptr<firmware::GridWallPieces> attach_wall_pieces(const Env& env, estimation::CommMap& map);
// Loads both, printing what is wrong; 0, or the exit code (1 bad input, 2 a map-aware map and
// no environment to count walls in).
int load_fitted_map(const std::string& cmap, const std::string& env_name, FittedMap& out);

// censored (may be empty): a second readings CSV of polls without a reply, rssi_dbm = the cutoff
// the signal was below (estimation/README.md, "Censored readings").
int run_fit(const std::string& data, const std::string& mean, const std::string& kernel, const std::string& env,
            int inducing, int inducing_steps, int budget_ms, bool no_readings, const std::string& out,
            const std::string& censored = "");
// full_precision prints %.17g (a double round-trips) instead of 3 decimals.
int run_predict(const std::string& cmap, const std::string& pairs, const std::string& env, bool with_noise,
                bool full_precision = false);
// values (may be empty): also the drawn cells as CSV, col,row,x,y,walls,mean_dbm,std_db (%.17g).
int run_render(const std::string& cmap, const std::string& env, const std::string& source, int scale,
               const std::string& out, const std::string& values = "");
// The stored readings (censored: the censored ones) as readings CSV on stdout.
int run_readings(const std::string& cmap, bool censored);
// Holds the map and answers framed queries on stdin/stdout until stdin ends (serve.cpp).
int run_serve(const std::string& cmap, const std::string& env);
int run_info(const std::string& cmap);
// Calibration against the truth_dbm column of `data`: RMSE, mean latent std, cover68/95 and MLPD
// (over the pairs whose truth is >= threshold, or all with all_pairs) and the Brier score of
// P(signal >= threshold both ways) over all pairs.
int run_score(const std::string& cmap, const std::string& data, const std::string& env, double threshold, bool all_pairs);

}  // namespace commap::map_tool
