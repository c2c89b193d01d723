#include "field_flags.h"

#include <array>
#include <utility>

namespace gearrattle::cli {
namespace {

// Proto field path -> flags, as declared in model_flags.cc and the commands.
constexpr std::array<std::pair<std::string_view, std::string_view>, 37> kFieldFlags{{
    {"model.gear_pair.pinion_teeth", "--pinion-teeth"},
    {"model.gear_pair.gear_teeth", "--gear-teeth"},
    {"model.gear_pair.module_mm", "--module-mm"},
    {"model.gear_pair.pressure_angle_deg", "--pressure-angle-deg"},
    {"model.gear_pair.pinion_inertia_kg_m2", "--pinion-inertia"},
    {"model.gear_pair.gear_inertia_kg_m2", "--gear-inertia"},
    {"model.gear_pair.half_backlash_m", "--half-backlash-um/--half-backlash-m"},
    {"model.gear_pair.mesh_stiffness_n_per_m", "--mesh-stiffness"},
    {"model.gear_pair.damping_ratio", "--damping-ratio"},
    {"model.loading.mean_force_n", "--mean-force"},
    {"model.loading.load_ratio", "--load-ratio"},
    {"model.loading.force_amplitude_n", "--force-amplitude"},
    {"model.loading.frequency_hz", "--frequency-hz"},
    {"model.loading.phase_rad", "--phase-rad"},
    {"model.loading.torques.driving_mean_nm", "--driving-mean-torque"},
    {"model.loading.torques.driving_amplitude_nm", "--driving-torque-amplitude"},
    {"model.loading.torques.load_mean_nm", "--load-mean-torque"},
    {"model.loading.torques.load_amplitude_nm", "--load-torque-amplitude"},
    {"model.loading.torques", "--driving-torque-amplitude/--load-torque-amplitude"},
    {"model.initial_state.x_m", "--x0-um/--x0-m"},
    {"model.initial_state.v_m_s", "--v0"},
    {"model.damping", "--damping"},
    {"model.solver.kind", "--solver"},
    {"model.solver.cvode_method", "--cvode-method"},
    {"model.solver.relative_tolerance", "--rtol"},
    {"model.solver.absolute_tolerance_m", "--atol-m"},
    {"t_end_s", "--t-end"},
    {"sample_dt_s", "--sample-dt"},
    {"sample_times_s", "--times"},
    {"chunk_samples", "--chunk-samples"},
    {"options.max_periods", "--max-periods"},
    {"options.max_multiplicity", "--max-multiplicity"},
    {"inner.parameter", "--param"},
    {"inner.values", "--values (or --from/--to/--steps)"},
    {"outer.parameter", "--outer-param"},
    {"outer.values", "--outer-values (or --outer-from/--outer-to/--outer-steps)"},
    {"continuation", "--continuation"},
}};

}  // namespace

std::string FlagForField(std::string_view proto_field) {
  // "sample_times_s[3]" and "inner.values[0]" are set by the flag of the whole list.
  const std::size_t bracket = proto_field.find('[');
  if (bracket != std::string_view::npos) proto_field = proto_field.substr(0, bracket);
  for (const auto& [field, flag] : kFieldFlags) {
    if (field == proto_field) return std::string(flag);
  }
  return {};
}

}  // namespace gearrattle::cli
