// The system of a `--system FILE.json` command: the file (system_file.h) with what the
// command line may change in it: --frequency-hz (the forcing frequency) and the solver
// flags (--solver, --rtol, --atol-m). Any other model flag is about a gear pair and is
// refused, naming it.
#pragma once

#include <string>

#include "gearrattle/v1/gearrattle.pb.h"
#include "model_inputs.h"

namespace gearrattle::cli {

// Throws UsageError for an unreadable file, a malformed one or a gear-pair flag.
gearrattle::v1::SystemSpec SystemSpecFromCommandLine(const std::string& path,
                                                     const ModelInputs& inputs);

}  // namespace gearrattle::cli
