// commap-map predict: mean and standard deviation for each pair of a CSV, in input order.
#include <cmath>

#include "common/file_io.hpp"
#include "tools/commap-map/map_tool.hpp"

namespace commap::map_tool {

int run_predict(const std::string& cmap, const std::string& pairs, const std::string& env_name, bool with_noise, bool full_precision) {
  using namespace estimation;
  using namespace commap::tools;
  FittedMap fitted;
  if (const int rc = load_fitted_map(cmap, env_name, fitted); rc != 0) return rc;
  const MapMeta& meta = fitted.meta;
  const std::unique_ptr<CommMap>& map = fitted.map;
  const std::optional<Env>& env = fitted.env;
  auto csv = read_csv(pairs, CsvKind::kPairs);
  if (!csv) return 1;
  // As score: an empty file (/dev/null, a header only) is a mistake, not a query of nothing.
  if (csv->rows.empty()) {
    std::fprintf(stderr, "commap-map: %s: no pairs\n", pairs.c_str());
    return 1;
  }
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
  for (std::size_t i = 0; i < q.size(); ++i) {
    if (full_precision) std::printf("%.17g,%.17g\n", mean[i], std::sqrt(var[i] + noise));
    else std::printf("%.3f,%.3f\n", mean[i], std::sqrt(var[i] + noise));
  }
  // A closed pipe or a full disk behind stdout is a failed write, not a success.
  if (const Status s = flush_stdout(); !s) {
    std::fprintf(stderr, "commap-map: %s\n", s.error().message.c_str());
    return 1;
  }
  return 0;
}

}  // namespace commap::map_tool
