// Drivelines: DrivelineSpec -> core::DrivelineModel, the resolved system back to a
// SystemSpec, a cached system result back to core, and the driveline's results. Nothing
// is checked here: core::ResolveDriveline names every bad field by its proto path.
#include <complex>
#include <utility>

#include "src/conversion.h"

namespace gearrattle::server {
namespace {

core::DrivelineBody FromProto(const v1::DrivelineBody& b) {
  core::DrivelineBody out;
  out.name = b.name();
  out.inertia_kg_m2 = b.inertia_kg_m2();
  out.drag_torque_nm = b.drag_torque_nm();
  out.viscous_drag_nm_s = b.viscous_drag_nm_s();
  out.viscous_drag_to_mean_speed = b.viscous_drag_to_mean_speed();
  out.load_torque_nm = b.load_torque_nm();
  out.drive_torque_nm = b.drive_torque_nm();
  if (b.has_bearing()) {
    out.bearing = core::DrivelineBearing{b.bearing().mass_kg(), b.bearing().stiffness_n_per_m(),
                                         b.bearing().damping_n_s_per_m(), b.bearing().clearance_m()};
  }
  return out;
}

std::vector<core::ClutchStage> FromProto(const google::protobuf::RepeatedPtrField<v1::ClutchStage>& stages) {
  std::vector<core::ClutchStage> out;
  for (const v1::ClutchStage& s : stages) {
    out.push_back({s.knee_rad(), s.stiffness_nm_per_rad(), s.damping_nm_s_per_rad()});
  }
  return out;
}

core::DrivelineMesh FromProto(const v1::DrivelineMesh& m) {
  core::DrivelineMesh out;
  out.name = m.name();
  out.driver = m.driver();
  out.driven = m.driven();
  out.driver_base_radius_m = m.driver_base_radius_m();
  out.driven_base_radius_m = m.driven_base_radius_m();
  out.driver_teeth = m.driver_teeth();
  out.driven_teeth = m.driven_teeth();
  out.module_mm = m.module_mm();
  if (m.has_pressure_angle_deg()) out.pressure_angle_deg = m.pressure_angle_deg();
  if (m.has_half_backlash_m()) out.half_backlash_m = m.half_backlash_m();
  if (m.has_mesh_stiffness_n_per_m()) out.mesh_stiffness_n_per_m = m.mesh_stiffness_n_per_m();
  if (m.has_damping_ratio()) out.damping_ratio = m.damping_ratio();
  if (m.has_damping_n_s_per_m()) out.damping_n_s_per_m = m.damping_n_s_per_m();
  out.linear_damping = m.linear_damping();
  return out;
}

}  // namespace

core::DrivelineModel FromProto(const v1::DrivelineSpec& spec) {
  core::DrivelineModel out;
  for (const v1::DrivelineBody& b : spec.bodies()) out.bodies.push_back(FromProto(b));
  for (const v1::DrivelineCoupling& c : spec.couplings()) {
    core::DrivelineCoupling coupling;
    coupling.name = c.name();
    coupling.input = c.input();
    coupling.output = c.output();
    coupling.stiffness_nm_per_rad = c.stiffness_nm_per_rad();
    coupling.damping_nm_s_per_rad = c.damping_nm_s_per_rad();
    coupling.drive_stages = FromProto(c.drive_stages());
    coupling.coast_stages = FromProto(c.coast_stages());
    out.couplings.push_back(std::move(coupling));
  }
  for (const v1::DrivelineMesh& m : spec.meshes()) out.meshes.push_back(FromProto(m));
  const v1::DrivelineExcitation& e = spec.excitation();
  out.excitation.body = e.body();
  out.excitation.speed_rpm = e.speed_rpm();
  if (e.has_firing_order()) out.excitation.firing_order = e.firing_order();
  if (e.has_prescribed()) out.excitation.prescribed = e.prescribed();
  for (const v1::Harmonic& h : e.acceleration_harmonics()) {
    out.excitation.acceleration_harmonics.push_back({h.order(), h.amplitude(), h.phase_rad()});
  }
  for (const v1::DrivelineTorque& t : e.torques()) {
    out.excitation.torques.push_back({t.body(), t.order(), t.amplitude_nm(), t.phase_rad()});
  }
  if (e.has_excitation_scale()) out.excitation.excitation_scale = e.excitation_scale();
  return out;
}

core::SystemSteadyOptions ToDrivelineSteadyOptions(const v1::SteadyOptions& options,
                                                   const v1::DrivelineSpec& spec,
                                                   const core::ResolvedDriveline& resolved) {
  v1::SystemSpec solver_only;
  *solver_only.mutable_solver() = spec.solver();
  core::SystemSteadyOptions out = ToSystemSteadyOptions(options, solver_only);
  out.average_periods = options.has_average_periods() ? options.average_periods() : kDrivelineAveragePeriods;
  if (!options.has_x_tolerance_m()) out.tolerance = core::DrivelineStrobeTolerance(resolved, out.solver);
  out.rate_extrema = true;  // the bodies' relative speed extrema
  return out;
}

void ToProto(const core::SystemModel& system, v1::SystemSpec* out) {
  out->mutable_coordinates()->Add(system.coordinates.begin(), system.coordinates.end());
  auto matrix = [](const core::SystemModel::Matrix& m, google::protobuf::RepeatedPtrField<v1::MatrixRow>* rows) {
    for (const std::vector<double>& row : m) rows->Add()->mutable_values()->Add(row.begin(), row.end());
  };
  matrix(system.mass, out->mutable_mass());
  matrix(system.stiffness, out->mutable_stiffness());
  matrix(system.damping, out->mutable_damping());
  for (const core::ClearanceSpec& c : system.clearances) {
    v1::SystemClearance* e = out->add_clearances();
    e->set_name(c.name);
    e->mutable_direction()->Add(c.direction.begin(), c.direction.end());
    if (c.upper) e->set_upper(*c.upper);
    if (c.lower) e->set_lower(*c.lower);
    e->set_stiffness(c.stiffness);
    e->set_damping(c.damping);
  }
  v1::SystemForcing* f = out->mutable_forcing();
  f->set_frequency_hz(system.forcing.frequency_hz);
  f->mutable_mean()->Add(system.forcing.mean.begin(), system.forcing.mean.end());
  for (const core::SystemHarmonic& h : system.forcing.harmonics) {
    v1::SystemHarmonic* p = f->add_harmonics();
    p->set_order(h.order);
    p->mutable_amplitude()->Add(h.amplitude.begin(), h.amplitude.end());
    p->mutable_phase_rad()->Add(h.phase_rad.begin(), h.phase_rad.end());
  }
}

ResolvedSystemRequest ResolvedSystemSpec(const v1::DrivelineSpec& driveline, const core::SystemLimits& limits) {
  const core::ResolvedDriveline resolved = core::ResolveDriveline(FromProto(driveline), limits);
  ResolvedSystemRequest out;
  ToProto(resolved.system, &out.system);
  *out.system.mutable_solver() = driveline.solver();
  std::vector<core::FieldViolation> violations;
  out.strobe_tolerance = core::DrivelineStrobeTolerance(resolved, FromProto(driveline.solver(), "driveline.solver", &violations));
  if (!violations.empty()) throw core::InvalidInputError(std::move(violations));
  return out;
}

core::SystemSteadyResult SystemResultFromProto(const v1::SystemSteadyResult& r) {
  core::SystemSteadyResult out;
  out.outcome = r.converged() ? core::SteadyOutcome::kConverged : core::SteadyOutcome::kNotConverged;
  out.multiplicity = r.multiplicity();
  out.averaged_periods = r.averaged_periods();
  out.duration_s = r.duration_s();
  for (const v1::SystemCoordinateResult& c : r.coordinates()) {
    core::CoordinateMetrics m;
    m.name = c.name();
    m.max = c.max();
    m.min = c.min();
    m.rms = c.rms();
    m.velocity_rms = c.velocity_rms();
    m.velocity_max = c.velocity_max();
    m.velocity_min = c.velocity_min();
    for (int k = 0; k < c.fourier_amplitudes_size() && k < 9; ++k) m.fourier_amplitudes[k] = c.fourier_amplitudes(k);
    for (int k = 0; k < c.fourier_real_size() && k < c.fourier_imag_size() && k < 9; ++k) {
      m.fourier_coefficients[k] = {c.fourier_real(k), c.fourier_imag(k)};
    }
    out.coordinates.push_back(std::move(m));
  }
  for (const v1::SystemClearanceResult& c : r.clearances()) {
    core::ClearanceMetrics m;
    m.name = c.name();
    m.entries_upper = c.entries_upper();
    m.entries_lower = c.entries_lower();
    m.contact_fraction_upper = c.contact_fraction_upper();
    m.contact_fraction_lower = c.contact_fraction_lower();
    m.impact_rate_hz = c.impact_rate_hz();
    m.impact_velocity_rms = c.impact_velocity_rms();
    m.impact_velocity_max = c.impact_velocity_max();
    m.dissipated_power_w = c.dissipated_power_w();
    out.clearances.push_back(std::move(m));
  }
  out.input_power_w = r.input_power_w();
  out.dissipated_power_w = r.dissipated_power_w();
  return out;
}

void ToProto(const core::DrivelineResult& r, v1::DrivelineResult* out) {
  for (const core::DrivelineContactResult& c : r.contacts) {
    v1::DrivelineContactResult* p = out->add_contacts();
    p->set_name(c.name);
    p->set_kind(c.kind);
    p->set_owner(c.owner);
    p->set_knee_rad(c.knee_rad);
    p->set_entries_drive(c.entries_drive);
    p->set_entries_coast(c.entries_coast);
    p->set_impact_rate_drive_hz(c.impact_rate_drive_hz);
    p->set_impact_rate_coast_hz(c.impact_rate_coast_hz);
    p->set_contact_fraction_drive(c.contact_fraction_drive);
    p->set_contact_fraction_coast(c.contact_fraction_coast);
    p->set_impact_velocity_rms(c.impact_velocity_rms);
    p->set_impact_velocity_max(c.impact_velocity_max);
    p->set_impact_energy_rate_w(c.impact_energy_rate_w);
    p->set_rattle_index(c.rattle_index);
    p->set_dissipated_power_w(c.dissipated_power_w);
  }
  for (const core::DrivelineBodyResult& b : r.bodies) {
    v1::DrivelineBodyResult* p = out->add_bodies();
    p->set_name(b.name);
    p->set_nominal_speed_rpm(b.nominal_speed_rpm);
    p->set_prescribed(b.prescribed);
    p->set_relative_max_rad(b.relative_max_rad);
    p->set_relative_min_rad(b.relative_min_rad);
    p->set_relative_rms_rad(b.relative_rms_rad);
    p->set_relative_speed_rms_rad_s(b.relative_speed_rms_rad_s);
    p->set_relative_speed_max_rad_s(b.relative_speed_max_rad_s);
    p->set_relative_speed_min_rad_s(b.relative_speed_min_rad_s);
    for (const core::DrivelineOrderLine& line : b.orders) {
      v1::DrivelineOrderLine* l = p->add_orders();
      l->set_engine_order(line.engine_order);
      l->set_angle_rad(line.angle_rad);
      l->set_speed_rad_s(line.speed_rad_s);
    }
    p->set_has_bearing(b.has_bearing);
    p->set_bearing_max_m(b.bearing_max_m);
    p->set_bearing_min_m(b.bearing_min_m);
    p->set_bearing_rms_m(b.bearing_rms_m);
  }
  out->set_input_power_w(r.input_power_w);
  out->set_dissipated_power_w(r.dissipated_power_w);
  out->set_load_power_w(r.load_power_w);
  out->set_prescribed_mean_torque_nm(r.prescribed_mean_torque_nm);
  out->set_impact_energy_rate_w(r.impact_energy_rate_w);
  out->set_rattle_index(r.rattle_index);
}

void AddDrivelineResult(const core::DrivelineModel& driveline, const core::ResolvedDriveline& resolved,
                        const v1::SystemSteadyResult& result, v1::DrivelineResult* out) {
  const bool metrics = result.converged() || (result.outcome() == v1::STEADY_OUTCOME_NOT_CONVERGED &&
                                              result.averaged_periods() > 0);
  if (!metrics || result.coordinates_size() != resolved.system.size() ||
      result.clearances_size() != static_cast<int>(resolved.system.clearances.size())) {
    return;
  }
  ToProto(core::DescribeDriveline(driveline, resolved, SystemResultFromProto(result)), out);
}

}  // namespace gearrattle::server
