// commap-map: the pieces its subcommands share (environment loading with wall counts and bounds,
// reading CSV files into pairs, error reporting). See tools/README.md, "commap-map".
#pragma once

#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "estimation/comm_map.hpp"
#include "estimation/map_file.hpp"
#include "tools/lib/readings_csv.hpp"
#include "planning/map_loader.hpp"

namespace commap::map_tool {

struct Env {
  std::string name;              // as given
  planning::LoadedMap map;
  double bounds[4] = {0, 0, 0, 0};  // xmin, ymin, xmax, ymax
};

// Loads an environment (name or .yaml); prints the error and returns nullopt on failure.
std::optional<Env> load_env(const std::string& name_or_path);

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

int run_fit(const std::string& data, const std::string& mean, const std::string& kernel, const std::string& env,
            int inducing, int inducing_steps, int budget_ms, bool no_readings, const std::string& out);
int run_predict(const std::string& cmap, const std::string& pairs, const std::string& env, bool with_noise);
int run_render(const std::string& cmap, const std::string& env, const std::string& source, int scale,
               const std::string& out);
int run_info(const std::string& cmap);

}  // namespace commap::map_tool
