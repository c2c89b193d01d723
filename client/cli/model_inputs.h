// ModelInputs: what the user asked for, as plain data in SI units, before it becomes a
// proto ModelSpec. Every field is optional; an unset field stays unset in the request so
// that the server applies its documented default. Filled from command-line flags
// (model_flags.h) or from a JSON "params" object (model_params_json.h), validated and
// converted in one place (here), so the two sources cannot drift apart.
#pragma once

#include <optional>
#include <string>

#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::cli {

struct ModelInputs {
  // "nonlinear" (GSND: damping only in contact) or "linear" (GSLD: damping always).
  std::optional<std::string> damping;

  // Loading: F_m with alpha or F_p, or else the four torques.
  std::optional<double> mean_force_n;
  std::optional<double> load_ratio;         // alpha = F_m / F_p, non-zero
  std::optional<double> force_amplitude_n;  // F_p > 0
  std::optional<double> driving_mean_torque_nm;
  std::optional<double> driving_torque_amplitude_nm;
  std::optional<double> load_mean_torque_nm;
  std::optional<double> load_torque_amplitude_nm;
  std::optional<double> frequency_hz;
  std::optional<double> phase_rad;

  // Gear pair.
  std::optional<double> module_mm;
  std::optional<int> pinion_teeth;
  std::optional<int> gear_teeth;
  std::optional<double> pinion_inertia_kg_m2;
  std::optional<double> gear_inertia_kg_m2;
  std::optional<double> pressure_angle_deg;
  std::optional<double> half_backlash_m;
  std::optional<double> mesh_stiffness_n_per_m;
  std::optional<double> damping_ratio;  // zeta in [0, 1)

  // Initial state at t = 0.
  std::optional<double> x0_m;
  std::optional<double> v0_m_s;

  // Solver: "exact" or "cvode"; the CVODE settings only with "cvode".
  std::optional<std::string> solver;
  std::optional<std::string> cvode_method;  // "adams" or "bdf"
  std::optional<double> relative_tolerance;
  std::optional<double> absolute_tolerance_m;

  // Steady-state search (steady, sweep, check).
  std::optional<int> max_periods;
  std::optional<int> max_multiplicity;

  bool HasTorques() const {
    return driving_mean_torque_nm || driving_torque_amplitude_nm || load_mean_torque_nm ||
           load_torque_amplitude_nm;
  }
};

// Checks what the client can judge without the server: enum spellings, conflicting
// alternatives and ranges that follow from the model's definition (zeta in [0, 1),
// alpha != 0, F_p > 0, f > 0). Physical plausibility (positive stiffness, teeth, ...) is
// the server's to judge: it answers INVALID_ARGUMENT with one violation per field.
// Throws UsageError naming the field, its value and the allowed range.
void ValidateModelInputs(const ModelInputs& inputs);

gearrattle::v1::ModelSpec ToModelSpec(const ModelInputs& inputs);
gearrattle::v1::SteadyOptions ToSteadyOptions(const ModelInputs& inputs);

// Enum spellings shared by flags, JSON params and output ("nonlinear", "cvode", ...).
gearrattle::v1::DampingLaw ParseDampingLaw(const std::string& name);
gearrattle::v1::SolverKind ParseSolverKind(const std::string& name);
gearrattle::v1::CvodeMethod ParseCvodeMethod(const std::string& name);
std::string DampingLawName(gearrattle::v1::DampingLaw law);
std::string SolverKindName(gearrattle::v1::SolverKind kind);
std::string CvodeMethodName(gearrattle::v1::CvodeMethod method);

}  // namespace gearrattle::cli
