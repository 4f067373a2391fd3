// Signal-model parameters from a TOML file (the [signal] table) or from "key=value" settings on
// a command line: the same keys and checks for both, applied over a base (the paper's defaults,
// or a preset). Bad input is an Error naming the file, line and key.
#pragma once

#include <string>
#include <string_view>

#include "common/result.hpp"
#include "hal/fake/signal_model.hpp"

namespace commap::hal::fake {

// The keys, as documented in planning/README.md.
inline constexpr const char* kSignalKeys =
    "preset, p_d0_dbm, d0_m, path_loss, wall_factor_db, max_walls, cutoff_dbm, max_dbm, range_m, "
    "noise_sigma_db, tx_offsets_db, tx_offset_sigma_db, tx_offset_seed";

// Applies the [signal] table of a TOML document over `base`. `source_name` names the text in
// errors (a file name). A `preset` key is applied first, then the other keys, whatever their
// order; tx_offset_sigma_db draws every robot's offset (seed tx_offset_seed, default 1) and
// tx_offsets_db then sets the first ones explicitly.
Result<SignalParams> parse_signal_params(std::string_view toml_text, std::string_view source_name,
                                         const SignalParams& base = {});

// Reads and parses a file.
Result<SignalParams> load_signal_params(const std::string& path, const SignalParams& base = {});

// One "key=value" setting (value in TOML syntax: 4.1, "20m", [0, 2.5]) over `base`.
Result<SignalParams> apply_signal_setting(std::string_view setting, const SignalParams& base);

}  // namespace commap::hal::fake
