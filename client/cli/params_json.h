// The "params" object: a run's inputs as one flat JSON object, written by the commands'
// --json output and read back by `check`. Its keys are the inputs' canonical names
// (input_schema.h: the flag with '_', e.g. "mean_force", "half_backlash_m",
// "pinion_inertia"); every other name of an input (aliases, the proto field name, the
// micrometre twin "half_backlash_um") is accepted when reading.
#pragma once

#include <string>

#include "cli_json.h"
#include "gearrattle/v1/gearrattle.pb.h"
#include "model_inputs.h"

namespace gearrattle::cli {

// Reads a params object; unknown keys, wrong types and one input given under two names
// are UsageErrors prefixed with `context` (e.g. "case 'f50': params").
ModelInputs ModelInputsFromJson(const Json& params, const std::string& context);

// Writes every input set in `spec` and `options` under its canonical key, SI units. An
// input without presence of its own (a torque, the initial state) counts as set when the
// message holding it is. Given a fully defaulted spec, the result pins a run: reading it
// back gives the same request whatever the server's defaults become.
Json ParamsJsonFromSpec(const gearrattle::v1::ModelSpec& spec,
                        const gearrattle::v1::SteadyOptions& options);

// A whole request's params object: each input of its model and of its options message
// under its canonical key (as above), then every other field the request sets (the
// command's own arguments: "continuation", "axis", "direction", ...) under its proto
// name, by the rules of message_json.h. Reading it back gives the same request.
Json RequestParamsJson(const google::protobuf::Message& request);

// Fills `request` (a fresh message of the request's type) from a params object written
// by RequestParamsJson, or by hand with any name of each input (aliases, flags, proto
// names). UsageErrors are prefixed with `context`, as for ModelInputsFromJson.
void RequestFromParamsJson(const Json& params, google::protobuf::Message* request,
                           const std::string& context);

// The request as the server will see it: `request` over `defaults` (from Describe), by
// protobuf's merge: set fields win, and a oneof member set in the request replaces the
// default's (torques replace the default forces).
gearrattle::v1::ModelSpec MergeOverDefaults(const gearrattle::v1::ModelSpec& defaults,
                                            const gearrattle::v1::ModelSpec& request);
// The same over a server's Describe answer, whose loose-gear defaults fill a request
// given as a loose gear (the default model is given as forces).
gearrattle::v1::ModelSpec MergeOverDefaults(const gearrattle::v1::DescribeResponse& server,
                                            const gearrattle::v1::ModelSpec& request);

}  // namespace gearrattle::cli
