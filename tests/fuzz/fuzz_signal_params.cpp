// libFuzzer target: signal-model parameter files and command-line settings
// (planning/signal_params.hpp). Any input must give parameters or an Error, never a crash; the
// parameters it accepts must pass the model's own checks.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "hal/fake/signal_params.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (const auto& r : {commap::hal::fake::parse_signal_params(text, "fuzz.toml"),
                        commap::hal::fake::apply_signal_setting(text, {})}) {
    if (!r.ok()) {
      if (r.error().message.empty()) std::abort();
      continue;
    }
    const commap::hal::fake::SignalParams& p = r.value();
    if (!(p.d0_m > 0) || !(p.cutoff_dbm < p.max_dbm) || p.max_walls < 0 || !(p.noise_sigma_db >= 0) ||
        !std::isfinite(commap::hal::fake::mean_signal_dbm(p, 10.0, 3))) {
      std::abort();
    }
  }
  return 0;
}
