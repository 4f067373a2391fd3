// commap-map predict: mean and standard deviation for each pair of a CSV, in input order.
#include <cmath>

#include "tools/commap-map/map_tool.hpp"

namespace commap::map_tool {

int run_predict(const std::string& cmap, const std::string& pairs, const std::string& env_name, bool with_noise) {
  using namespace estimation;
  using namespace commap::tools;
  MapMeta meta;
  auto map = load_cmap(cmap, meta);
  if (!map) return 1;
  if (!map->ready()) { std::fprintf(stderr, "commap-map: %s: the map holds no posterior (never fitted)\n", cmap.c_str()); return 1; }
  const std::string use_env = env_name.empty() ? meta.env : env_name;
  std::optional<Env> env;
  if (!use_env.empty()) {
    int rc = 0;
    env = load_env(use_env, &rc);
    if (!env) return rc;
    warn_if_other_env(cmap, meta, *env);
  } else if (map->config().mean == MeanKind::kMapAware) {
    std::fprintf(stderr, "commap-map: %s uses the map-aware mean: give --env to count walls\n", cmap.c_str());
    return 2;
  }
  auto csv = read_csv(pairs, CsvKind::kPairs);
  if (!csv) return 1;
  if (env) {
    if (!check_bounds(pairs, csv->rows, env->bounds)) return 1;
    count_walls(*env, csv->rows);
  } else if (meta.has_bounds && !check_bounds(pairs, csv->rows, meta.bounds)) {
    return 1;
  }
  std::vector<LocationPair> q;
  q.reserve(csv->rows.size());
  for (const auto& r : csv->rows) q.push_back(r.pair);
  warn_far_pairs(pairs, *map, meta, q);
  std::vector<double> mean(q.size()), var(q.size());
  map->predict(q, mean, var);
  const double noise = with_noise ? map->hyper().noise_var : 0.0;
  std::printf("mean_dbm,std_db\n");
  for (std::size_t i = 0; i < q.size(); ++i) std::printf("%.3f,%.3f\n", mean[i], std::sqrt(var[i] + noise));
  // A closed pipe or a full disk behind stdout is a failed write, not a success.
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::fprintf(stderr, "commap-map: standard output: write failed\n");
    return 1;
  }
  return 0;
}

}  // namespace commap::map_tool
