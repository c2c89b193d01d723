#include "model_inputs.h"

#include <algorithm>
#include <cctype>

#include "errors.h"
#include "number_parsing.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

std::string Lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

// "damping_ratio (--damping-ratio)": the JSON key and the flag, since inputs come from both.
std::string Label(const std::string& key) {
  std::string flag = key;
  std::replace(flag.begin(), flag.end(), '_', '-');
  return key + " (--" + flag + ")";
}

[[noreturn]] void ThrowOutOfRange(const std::string& key, double value,
                                  const std::string& allowed) {
  throw UsageError(Label(key) + " = " + FormatDouble(value) + " is outside the allowed range " +
                   allowed);
}

}  // namespace

v1::DampingLaw ParseDampingLaw(const std::string& name) {
  const std::string lower = Lowercase(name);
  if (lower == "nonlinear" || lower == "gsnd") return v1::DAMPING_LAW_NONLINEAR;
  if (lower == "linear" || lower == "gsld") return v1::DAMPING_LAW_LINEAR;
  throw UsageError(Label("damping") + " = '" + name + "' is not one of: nonlinear, linear");
}

v1::SolverKind ParseSolverKind(const std::string& name) {
  const std::string lower = Lowercase(name);
  if (lower == "exact") return v1::SOLVER_KIND_EXACT;
  if (lower == "cvode") return v1::SOLVER_KIND_CVODE;
  throw UsageError(Label("solver") + " = '" + name + "' is not one of: exact, cvode");
}

v1::CvodeMethod ParseCvodeMethod(const std::string& name) {
  const std::string lower = Lowercase(name);
  if (lower == "adams") return v1::CVODE_METHOD_ADAMS;
  if (lower == "bdf") return v1::CVODE_METHOD_BDF;
  throw UsageError(Label("cvode_method") + " = '" + name + "' is not one of: adams, bdf");
}

// The proto's UNSPECIFIED values mean the documented defaults, so they print as those.
std::string DampingLawName(v1::DampingLaw law) {
  return law == v1::DAMPING_LAW_LINEAR ? "linear" : "nonlinear";
}
std::string SolverKindName(v1::SolverKind kind) {
  return kind == v1::SOLVER_KIND_CVODE ? "cvode" : "exact";
}
std::string CvodeMethodName(v1::CvodeMethod method) {
  return method == v1::CVODE_METHOD_BDF ? "bdf" : "adams";
}

void ValidateModelInputs(const ModelInputs& inputs) {
  if (inputs.damping) ParseDampingLaw(*inputs.damping);
  if (inputs.solver) ParseSolverKind(*inputs.solver);
  if (inputs.cvode_method) ParseCvodeMethod(*inputs.cvode_method);

  // The loading alternatives of the proto's oneof: say which two were given.
  if (inputs.load_ratio && inputs.force_amplitude_n) {
    throw UsageError("conflicting loading: " + Label("load_ratio") + " = " +
                     FormatDouble(*inputs.load_ratio) + " and " + Label("force_amplitude") + " = " +
                     FormatDouble(*inputs.force_amplitude_n) +
                     "; give the amplitude either as a load ratio or as a force");
  }
  if (inputs.HasTorques() &&
      (inputs.mean_force_n || inputs.load_ratio || inputs.force_amplitude_n)) {
    throw UsageError(
        "conflicting loading: the torques (--driving-mean-torque, --driving-torque-amplitude, "
        "--load-mean-torque, --load-torque-amplitude) replace --mean-force, --load-ratio and "
        "--force-amplitude; give one or the other");
  }

  if (inputs.damping_ratio && !(*inputs.damping_ratio >= 0.0 && *inputs.damping_ratio < 1.0)) {
    ThrowOutOfRange("damping_ratio", *inputs.damping_ratio, "[0, 1)");
  }
  if (inputs.load_ratio && *inputs.load_ratio == 0.0) {
    ThrowOutOfRange("load_ratio", *inputs.load_ratio,
                    "(any non-zero value; for F_m = 0 give --force-amplitude)");
  }
  if (inputs.force_amplitude_n && !(*inputs.force_amplitude_n > 0.0)) {
    ThrowOutOfRange("force_amplitude", *inputs.force_amplitude_n, "(0, inf) N");
  }
  if (inputs.frequency_hz && !(*inputs.frequency_hz > 0.0)) {
    ThrowOutOfRange("frequency_hz", *inputs.frequency_hz, "(0, inf) Hz");
  }

  const bool cvode = inputs.solver && ParseSolverKind(*inputs.solver) == v1::SOLVER_KIND_CVODE;
  if (!cvode && (inputs.cvode_method || inputs.relative_tolerance || inputs.absolute_tolerance_m)) {
    throw UsageError(
        "--cvode-method, --rtol and --atol-m apply only with --solver cvode (solver is " +
        inputs.solver.value_or("exact") + ")");
  }
  if (inputs.relative_tolerance && !(*inputs.relative_tolerance > 0.0)) {
    ThrowOutOfRange("rtol", *inputs.relative_tolerance, "(0, inf)");
  }
  if (inputs.absolute_tolerance_m && !(*inputs.absolute_tolerance_m > 0.0)) {
    ThrowOutOfRange("atol_m", *inputs.absolute_tolerance_m, "(0, inf) m");
  }
}

v1::ModelSpec ToModelSpec(const ModelInputs& inputs) {
  ValidateModelInputs(inputs);
  v1::ModelSpec spec;
  if (inputs.damping) spec.set_damping(ParseDampingLaw(*inputs.damping));

  v1::GearPair& pair = *spec.mutable_gear_pair();
  if (inputs.pinion_teeth) pair.set_pinion_teeth(*inputs.pinion_teeth);
  if (inputs.gear_teeth) pair.set_gear_teeth(*inputs.gear_teeth);
  if (inputs.module_mm) pair.set_module_mm(*inputs.module_mm);
  if (inputs.pressure_angle_deg) pair.set_pressure_angle_deg(*inputs.pressure_angle_deg);
  if (inputs.pinion_inertia_kg_m2) pair.set_pinion_inertia_kg_m2(*inputs.pinion_inertia_kg_m2);
  if (inputs.gear_inertia_kg_m2) pair.set_gear_inertia_kg_m2(*inputs.gear_inertia_kg_m2);
  if (inputs.half_backlash_m) pair.set_half_backlash_m(*inputs.half_backlash_m);
  if (inputs.mesh_stiffness_n_per_m)
    pair.set_mesh_stiffness_n_per_m(*inputs.mesh_stiffness_n_per_m);
  if (inputs.damping_ratio) pair.set_damping_ratio(*inputs.damping_ratio);

  v1::Loading& loading = *spec.mutable_loading();
  if (inputs.mean_force_n) loading.set_mean_force_n(*inputs.mean_force_n);
  if (inputs.load_ratio) loading.set_load_ratio(*inputs.load_ratio);
  if (inputs.force_amplitude_n) loading.set_force_amplitude_n(*inputs.force_amplitude_n);
  if (inputs.HasTorques()) {
    // The torques travel together; an unset one is zero, as in the paper's eq. 2.
    v1::Torques& torques = *loading.mutable_torques();
    torques.set_driving_mean_nm(inputs.driving_mean_torque_nm.value_or(0.0));
    torques.set_driving_amplitude_nm(inputs.driving_torque_amplitude_nm.value_or(0.0));
    torques.set_load_mean_nm(inputs.load_mean_torque_nm.value_or(0.0));
    torques.set_load_amplitude_nm(inputs.load_torque_amplitude_nm.value_or(0.0));
  }
  if (inputs.frequency_hz) loading.set_frequency_hz(*inputs.frequency_hz);
  if (inputs.phase_rad) loading.set_phase_rad(*inputs.phase_rad);

  if (inputs.x0_m || inputs.v0_m_s) {
    spec.mutable_initial_state()->set_x_m(inputs.x0_m.value_or(0.0));
    spec.mutable_initial_state()->set_v_m_s(inputs.v0_m_s.value_or(0.0));
  }

  if (inputs.solver) spec.mutable_solver()->set_kind(ParseSolverKind(*inputs.solver));
  if (inputs.cvode_method) {
    spec.mutable_solver()->set_cvode_method(ParseCvodeMethod(*inputs.cvode_method));
  }
  if (inputs.relative_tolerance) {
    spec.mutable_solver()->set_relative_tolerance(*inputs.relative_tolerance);
  }
  if (inputs.absolute_tolerance_m) {
    spec.mutable_solver()->set_absolute_tolerance_m(*inputs.absolute_tolerance_m);
  }
  return spec;
}

v1::SteadyOptions ToSteadyOptions(const ModelInputs& inputs) {
  v1::SteadyOptions options;
  if (inputs.max_periods) options.set_max_periods(*inputs.max_periods);
  if (inputs.max_multiplicity) options.set_max_multiplicity(*inputs.max_multiplicity);
  return options;
}

}  // namespace gearrattle::cli
