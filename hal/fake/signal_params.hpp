// Signal-model parameters from a TOML file (the [signal] table) or from "key=value" settings on
// a command line: the same keys and checks for both, applied over a base (the paper's defaults,
// or a preset). Bad input is an Error naming the file, line and key.
#pragma once

#include <span>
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

// Why no robot could ever hear another under `p` (the strongest mean signal, at d0_m from the
// loudest transmitter, is not above cutoff_dbm), or "" when one can.
std::string inaudible(const SignalParams& p);

// Reads and parses a file. `audible`: a file whose parameters no robot could hear under
// (inaudible) is refused too, named at its cutoff_dbm (or p_d0_dbm, tx offsets) line: for a
// caller with nothing else to change them.
Result<SignalParams> load_signal_params(const std::string& path, const SignalParams& base = {}, bool audible = false);

// One "key=value" setting (value in TOML syntax: 4.1, "20m", [0, 2.5]) over `base`.
Result<SignalParams> apply_signal_setting(std::string_view setting, const SignalParams& base);

// Several "key=value" settings over `base` as one [signal] table, as a file's: every key a file
// takes (tx_offset_seed with tx_offset_sigma_db among them), each value checked, then the keys
// that tie together (cutoff_dbm below max_dbm) checked on the whole, so their order does not
// matter. A key given again replaces its earlier value. Errors name the setting at fault
// ("--signal cutoff_dbm=-100: ...").
Result<SignalParams> apply_signal_settings_together(std::span<const std::string> settings, const SignalParams& base);

}  // namespace commap::hal::fake
