// The model flags shared by the model commands (--damping, --load-ratio, ...) and the
// steady-state flags (--max-periods, ...): one flag per input of the proto's schema
// (input_schema.h), its names, help and unit from the field's (input) option. Values
// land in a ModelInputs while CLI11 parses; ToModelSpec checks the combinations.
#pragma once

#include <CLI/CLI.hpp>

#include "model_inputs.h"

namespace gearrattle::cli {

// Registers a flag for every model input on `command`.
void AddModelFlags(CLI::App* command, ModelInputs* inputs);

// Registers a flag for every steady-state option (steady, sweep, check, continue, ...).
void AddSteadyFlags(CLI::App* command, ModelInputs* inputs);
// The shooting options (orbit) and the Lyapunov options (lyapunov, bifurcation).
void AddShootingFlags(CLI::App* command, ModelInputs* inputs);
void AddLyapunovFlags(CLI::App* command, ModelInputs* inputs);

}  // namespace gearrattle::cli
