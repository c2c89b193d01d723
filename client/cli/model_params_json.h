// The "params" object: a model's inputs as JSON, written by `steady --json` and `sweep
// --json` and read back by `check`. Names follow the project's reference data
// (../shared/reference/public.json: mean_force, half_backlash_m, pinion_inertia, ...);
// the CLI flag names (mean-force, half-backlash-um, ...) and the proto field names
// (mean_force_n, mesh_stiffness_n_per_m, ...) are accepted as aliases when reading.
#pragma once

#include <string>

#include "cli_json.h"
#include "gearrattle/v1/gearrattle.pb.h"
#include "model_inputs.h"

namespace gearrattle::cli {

// Reads a params object; unknown keys, wrong types and keys given twice (e.g. x0_m and
// x0_um) are UsageErrors prefixed with `context` (e.g. "case 'f50': params").
ModelInputs ModelInputsFromJson(const Json& params, const std::string& context);

// Writes the fields set in `spec` (and `options`) under the canonical names, SI units.
// Given a fully defaulted spec, the result pins a run: reading it back gives the same
// request whatever the server's defaults become.
Json ParamsJsonFromSpec(const gearrattle::v1::ModelSpec& spec,
                        const gearrattle::v1::SteadyOptions& options);

// The request as the server will see it: `request` over `defaults` (from Describe). The
// loading alternatives follow the proto's oneof; torques also drop the default F_m, which
// they replace.
gearrattle::v1::ModelSpec MergeOverDefaults(const gearrattle::v1::ModelSpec& defaults,
                                            const gearrattle::v1::ModelSpec& request);

}  // namespace gearrattle::cli
