// The model flags shared by simulate, steady and sweep (--damping, --load-ratio, ...),
// parsed strictly into ModelInputs. Flags in micrometres (--half-backlash-um, --x0-um) are
// converted to metres here; their metre twins (--half-backlash-m, --x0-m) exist so that a
// value read from JSON output can be passed back without a decimal round trip.
#pragma once

#include <CLI/CLI.hpp>

#include "model_inputs.h"

namespace gearrattle::cli {

// Registers the model flags on `command`; values land in `*inputs` while CLI11 parses.
// Call ValidateModelInputs (or ToModelSpec) after parsing for the cross-field checks.
void AddModelFlags(CLI::App* command, ModelInputs* inputs);

// --max-periods and --max-multiplicity (steady, sweep).
void AddSteadyFlags(CLI::App* command, ModelInputs* inputs);

}  // namespace gearrattle::cli
