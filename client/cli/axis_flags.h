// The flags of one parameter axis (--param with --values or --from/--to/--steps, under
// a prefix for a second axis), shared by `sweep` and `bifurcation`, and the mapping of
// a parameter's name to the proto's SweepParameter, which `continue` uses too.
#pragma once

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

#include "gearrattle/v1/gearrattle.pb.h"
#include "input_schema.h"

namespace gearrattle::cli {

// One axis as given on the command line: a list, or a linear range of `steps` points.
struct AxisFlags {
  std::string parameter;
  std::optional<std::vector<double>> values;
  std::optional<double> from;
  std::optional<double> to;
  std::optional<int> steps;
};

// The SweepParameter a name stands for: the value's own name ("mesh_stiffness_n_per_m"),
// or any name of the input it sets (--mesh-stiffness, alpha, ...), read from the proto.
// Throws UsageError naming `flag` and the known names.
gearrattle::v1::SweepParameter ParseSweepParameter(const std::string& name, const std::string& flag);

// The model input a parameter sets (its (sets) option), for reporting each point's
// inputs.
const InputField& InputOf(gearrattle::v1::SweepParameter parameter);

// "frequency_hz" for SWEEP_PARAMETER_FREQUENCY_HZ.
std::string ParameterName(gearrattle::v1::SweepParameter parameter);
// What a system's axis varies, as its lines print it: its path, or the named parameter.
std::string SystemAxisName(const gearrattle::v1::SweepAxis& axis);

// The axis as the request carries it: the listed values, or the range for the server to
// lay out (the grid is computed in one place, the server's plan). Throws UsageError.
void FillAxis(const AxisFlags& axis, const std::string& flag_prefix, gearrattle::v1::SweepAxis* out);

// Whether a system's --param NAME is a path for the server to parse (system_parameter:
// "clearances[stop].upper", "stiffness[0][1]") rather than the gear pair's name of the
// frequency or the excitation scale, which keep their enum (and their requests as before).
bool IsSystemParameterPath(const std::string& name);
// A system's axis: the values as FillAxis checks them, the parameter as its enum or,
// for a path, in system_parameter.
void FillSystemAxis(const AxisFlags& axis, const std::string& flag_prefix,
                    gearrattle::v1::SweepAxis* out);

// Registers --<prefix>param, --<prefix>values, --<prefix>from, --<prefix>to and
// --<prefix>steps in `group`.
void AddAxisFlags(CLI::App* command, AxisFlags* axis, const std::string& prefix,
                  const std::string& group);

}  // namespace gearrattle::cli
