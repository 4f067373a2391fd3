// The true signal a tool's command line chooses: the seed's model with its parameters, or the
// realistic test signal (realistic_signal.hpp) refined by its own keys. commap-world and
// commap-sim read `--signal` settings through this one parser, so both accept the same presets
// and keys and report them the same way.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>

#include "common/result.hpp"
#include "hal/fake/realistic_signal.hpp"
#include "hal/fake/signal_model.hpp"

namespace commap::hal::fake {

struct TrueSignalSettings {
  SignalParams params = paper_signal_params();  // the seed's model, or the realistic one's base
  std::optional<RealisticParams> realistic;     // set by the preset "realistic"
};

// Applies command-line settings in order over `s`: a bare name (realistic, 20m) is a preset; a
// key=value is a SignalParams key (signal_params.hpp) or, after the realistic preset, one of
// kRealisticKeys. A later preset replaces an earlier one. On error `s` is unspecified and the
// message names the setting ("--signal GIVEN: ...").
Status apply_signal_settings(std::span<const std::string> settings, TrueSignalSettings& s);

// The signal the settings describe. The seed's model keeps a reference to `grid` (it must
// outlive the result); the realistic one copies it.
std::unique_ptr<TrueSignal> make_true_signal(const planning::OccupancyGrid& grid, const TrueSignalSettings& s);

}  // namespace commap::hal::fake
