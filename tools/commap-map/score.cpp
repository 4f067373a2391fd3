// commap-map score: how good and how honest a map is, against test pairs whose noiseless truth
// is known (a truth_dbm column: commap-world sample --truth-pairs or --truth). Prints RMSE, mean
// latent std, coverage of the 68 % and 95 % intervals, the mean log predictive density of the
// truth, and the Brier score of the link probability.
#include <cmath>
#include <numbers>

#include "tools/commap-map/map_tool.hpp"
#include "tools/lib/link_score.hpp"

namespace commap::map_tool {

using tools::probability_above;
using tools::same_prediction;

int run_score(const std::string& cmap, const std::string& data, const std::string& env_name, double threshold,
              bool all_pairs) {
  using namespace estimation;
  using namespace commap::tools;
  FittedMap fitted;
  if (const int rc = load_fitted_map(cmap, env_name, fitted); rc != 0) return rc;
  const MapMeta& meta = fitted.meta;
  const std::unique_ptr<CommMap>& map = fitted.map;
  const std::optional<Env>& env = fitted.env;
  auto csv = read_csv(data, CsvKind::kPairs);
  if (!csv) return 1;
  if (csv->rows.empty()) { std::fprintf(stderr, "commap-map: %s: no pairs\n", data.c_str()); return 1; }
  if (!csv->rows.front().has_truth) {
    std::fprintf(stderr,
                 "commap-map: %s: no truth_dbm column (the header must name it; commap-world sample --truth-pairs "
                 "writes one)\n",
                 data.c_str());
    return 1;
  }
  if (env) {
    if (!check_bounds(data, csv->rows, env->bounds)) return 1;
    count_walls(*env, csv->rows);
  } else if (meta.has_bounds && !check_bounds(data, csv->rows, meta.bounds)) {
    return 1;
  }
  const std::size_t n = csv->rows.size();
  // Both directions of every pair: the forward ones, then the reversed ones.
  std::vector<LocationPair> q;
  q.reserve(2 * n);
  for (const auto& r : csv->rows) q.push_back(r.pair);
  for (const auto& r : csv->rows) q.push_back({r.pair.dst, r.pair.src, r.pair.walls});
  warn_far_pairs(data, *map, meta, std::span<const LocationPair>(q.data(), n));
  std::vector<double> mean(2 * n), var(2 * n);
  map->predict(q, mean, var);

  // A latent variance of exactly 0 (a collapsed fit) would make the density of any other value
  // -infinity: floored at 1e-6 dB^2, so that the MLPD reports the overconfidence as a large
  // negative number instead.
  constexpr double kMinVar = 1e-6;
  double se = 0, sd_sum = 0, lpd = 0, brier = 0;
  std::size_t used = 0, in68 = 0, in95 = 0, one_event = 0, links = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = csv->rows[i].truth_dbm;
    // The truth is symmetric when the simulation has no transmit offsets (both of its models):
    // a link exists when the truth is at or above the threshold (so both ways).
    const bool link = t >= threshold;
    links += link ? 1 : 0;
    const double p1 = probability_above(mean[i], var[i], threshold), p2 = probability_above(mean[n + i], var[n + i], threshold);
    double p = p1 * p2;  // independence of the two directions: an approximation (they correlate)
    if (same_prediction(mean[i], var[i], mean[n + i], var[n + i])) {
      p = p1;
      ++one_event;
    }
    brier += (p - (link ? 1.0 : 0.0)) * (p - (link ? 1.0 : 0.0));
    if (!all_pairs && !link) continue;
    ++used;
    const double v = std::max(var[i], kMinVar), sd = std::sqrt(var[i]), e = mean[i] - t;
    se += e * e;
    sd_sum += sd;
    in68 += std::fabs(e) <= sd ? 1 : 0;
    in95 += std::fabs(e) <= 1.96 * sd ? 1 : 0;
    lpd += -0.5 * std::log(2.0 * std::numbers::pi * v) - 0.5 * e * e / v;
  }
  std::printf("pairs %zu, %zu with a link (truth >= %g dBm); %s\n", n, links, threshold,
              all_pairs ? "RMSE, std, coverage and MLPD over all pairs" : "RMSE, std, coverage and MLPD over the pairs with a link");
  if (used == 0) {
    std::printf("rmse_db -\nmean_std_db -\ncover68 -\ncover95 -\nmlpd -\n");
  } else {
    const double u = static_cast<double>(used);
    std::printf("rmse_db %.3f\n", std::sqrt(se / u));
    std::printf("mean_std_db %.3f\n", sd_sum / u);
    std::printf("cover68 %.3f\n", static_cast<double>(in68) / u);
    std::printf("cover95 %.3f\n", static_cast<double>(in95) / u);
    std::printf("mlpd %.3f\n", lpd / u);
  }
  std::printf("brier %.4f\n", brier / static_cast<double>(n));
  std::printf("link probability: %s\n",
              one_event == n   ? "the map predicts the same both ways, so P(both ways) = P(one way)"
              : one_event == 0 ? "P(a->b) * P(b->a), the directions taken as independent (an approximation)"
                               : "P(a->b) * P(b->a) (independence, an approximation) where the directions differ");
  return 0;
}

}  // namespace commap::map_tool
