// Which command-line flag sets a request field, so that an error from the server can
// name what the user typed ("--damping-ratio") and not only the proto path.
#pragma once

#include <string>
#include <string_view>

namespace gearrattle::cli {

// The flag (or "--a/--b" when several flags set the field) for a proto field path such
// as "model.gear_pair.damping_ratio" or "sample_times_s[3]"; empty when no flag sets it.
// Model and steady inputs come from the schema (input_schema.h); the few fields of the
// commands themselves (t_end_s, the sweep axes) from a table here.
std::string FlagForField(std::string_view proto_field);

}  // namespace gearrattle::cli
