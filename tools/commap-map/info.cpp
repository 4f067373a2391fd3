// commap-map info: what a .cmap holds (settings, parameters, counts, fit time).
#include <cmath>

#include "tools/commap-map/map_tool.hpp"

namespace commap::map_tool {

int run_info(const std::string& cmap) {
  using namespace estimation;
  MapMeta meta;
  auto map = load_cmap(cmap, meta);
  if (!map) return 1;
  const auto& c = map->config();
  const auto& h = map->hyper();
  std::printf("file            %s (format version %u)\n", cmap.c_str(), meta.version);
  std::printf("environment     %s\n", meta.env.empty() ? "(none)" : meta.env.c_str());
  if (meta.has_bounds) std::printf("bounds          [%g, %g] x [%g, %g] m\n", meta.bounds[0], meta.bounds[2], meta.bounds[1], meta.bounds[3]);
  std::printf("mean            %s", to_string(c.mean));
  if (c.mean == MeanKind::kConstant) std::printf(" (%.2f dBm)\n", h.beta[0]);
  else if (c.mean == MeanKind::kPathLoss) std::printf(" (%.2f dBm at %g m, exponent %.3f)\n", h.beta[0], c.d0, h.beta[1]);
  else std::printf(" (%.2f dBm at %g m, exponent %.3f, %.2f dB per wall up to %d walls)\n", h.beta[0], c.d0, h.beta[1], h.beta[2], c.wall_cap);
  std::printf("kernel          %s RBF, lengthscale %.3f m (source) %.3f m (destination)\n", to_string(c.kernel), h.lengthscale[0], h.lengthscale[1]);
  std::printf("signal sd       %.3f dB\n", std::sqrt(h.signal_var));
  std::printf("noise sd        %.3f dB\n", std::sqrt(h.noise_var));
  std::printf("inducing pairs  %d (configured %d)\n", map->inducing_count(), c.inducing);
  // The local exact correction (estimation/README.md, "Local correction"), rebuilt from the
  // file's readings: what its leave-one-out chose.
  if (const auto& lc = map->local_correction(); lc.ready())
    std::printf("local corr.     lengthscale %.2f m, signal sd %.3f dB, noise sd %.3f dB\n", lc.hyper().lengthscale,
                std::sqrt(lc.hyper().signal_var), std::sqrt(lc.hyper().noise_var));
  else
    std::printf("local corr.     none (%s)\n", c.local_correction ? "no readings or no posterior" : "turned off");
  std::printf("readings        %zu stored in the file\n", map->store().size());
  if (map->store().censored_size() > 0)
    std::printf("censored        %zu polls without a reply, in the posterior through EP (%u sweeps on load)\n",
                map->store().censored_size(), map->ep_sweeps());
  std::printf("posterior       %s, bound %.2f\n", map->ready() ? "ready" : "none", map->bound());
  std::printf("fits            %u (%u bound evaluations in all, %u numeric failures)\n", map->fits(), map->total_evaluations(), map->numeric_failures());
  std::printf("last fit time   %.1f ms\n", meta.fit_time_ms);
  return 0;
}

}  // namespace commap::map_tool
