#include "src/conversion.h"

#include <algorithm>
#include <cctype>
#include <utility>

namespace gearrattle::server {
namespace {

using core::FieldViolation;
using core::InvalidInputError;

// Enum values a newer client may send that this server does not know: proto3 keeps
// them as plain integers, so they must be rejected here rather than cast.
FieldViolation UnknownEnum(std::string field, int value, std::string allowed) {
  return {std::move(field), std::to_string(value), std::move(allowed), {}};
}

core::GearPairSpec FromProto(const v1::GearPair& g) {
  core::GearPairSpec out;  // the defaults, overwritten field by field when set
  if (g.has_pinion_teeth()) out.pinion_teeth = g.pinion_teeth();
  if (g.has_gear_teeth()) out.gear_teeth = g.gear_teeth();
  if (g.has_module_mm()) out.module_mm = g.module_mm();
  if (g.has_pressure_angle_deg()) out.pressure_angle_deg = g.pressure_angle_deg();
  if (g.has_pinion_inertia_kg_m2()) out.pinion_inertia_kg_m2 = g.pinion_inertia_kg_m2();
  if (g.has_gear_inertia_kg_m2()) out.gear_inertia_kg_m2 = g.gear_inertia_kg_m2();
  if (g.has_half_backlash_m()) out.half_backlash_m = g.half_backlash_m();
  if (g.has_mesh_stiffness_n_per_m()) out.mesh_stiffness_n_per_m = g.mesh_stiffness_n_per_m();
  if (g.has_damping_ratio()) out.damping_ratio = g.damping_ratio();
  if (g.has_free_flight_damping_n_s_per_m()) {
    out.free_flight_damping_n_s_per_m = g.free_flight_damping_n_s_per_m();
  }
  if (g.has_mesh_cycle()) out.mesh_cycle = MeshCycleFromProto(g.mesh_cycle());
  return out;
}

core::LooseGearSpec FromProto(const v1::LooseGear& g) {
  core::LooseGearSpec out;
  if (g.has_shaft_speed_rpm()) out.shaft_speed_rpm = g.shaft_speed_rpm();
  if (g.has_firing_order()) out.firing_order = g.firing_order();
  out.acceleration_harmonics = HarmonicsFromProto(g.acceleration_harmonics());
  if (g.has_excitation_scale()) out.excitation_scale = g.excitation_scale();
  if (g.has_drag_torque_nm()) out.drag_torque_nm = g.drag_torque_nm();
  if (g.has_viscous_drag_nm_s()) out.viscous_drag_nm_s = g.viscous_drag_nm_s();
  return out;
}

core::LoadingSpec FromProto(const v1::Loading& l) {
  core::LoadingSpec out;
  switch (l.form_case()) {
    case v1::Loading::kForces: {
      const v1::Forces& f = l.forces();
      if (f.has_mean_force_n()) out.mean_force_n = f.mean_force_n();
      if (f.amplitude_case() == v1::Forces::kLoadRatio) out.load_ratio = f.load_ratio();
      if (f.amplitude_case() == v1::Forces::kForceAmplitudeN) {
        out.force_amplitude_n = f.force_amplitude_n();
      }
      break;  // no amplitude: core applies kDefaultLoadRatio
    }
    case v1::Loading::kTorques: {
      const v1::Torques& t = l.torques();
      out.torques = core::TorqueLoading{t.driving_mean_nm(), t.driving_amplitude_nm(),
                                        t.load_mean_nm(), t.load_amplitude_nm()};
      break;
    }
    case v1::Loading::kLooseGear: out.loose_gear = FromProto(l.loose_gear()); break;
    case v1::Loading::FORM_NOT_SET: break;  // the default forces
  }
  if (l.has_frequency_hz()) out.frequency_hz = l.frequency_hz();
  if (l.has_phase_rad()) out.phase_rad = l.phase_rad();
  out.harmonics = HarmonicsFromProto(l.harmonics());
  return out;
}

constexpr std::string_view kSweepParameterPrefix = "SWEEP_PARAMETER_";

// SWEEP_PARAMETER_MESH_STIFFNESS_N_PER_M <-> "mesh_stiffness_n_per_m": the proto's
// value names are core's names, so no table of parameters is kept here.
std::string LowerName(std::string_view upper) {
  std::string name(upper);
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return name;
}

core::ContinuationDirection FromProto(v1::Continuation continuation,
                                      std::vector<FieldViolation>* violations) {
  switch (continuation) {
    case v1::CONTINUATION_NONE: return core::ContinuationDirection::kNone;
    case v1::CONTINUATION_FORWARD: return core::ContinuationDirection::kForward;
    case v1::CONTINUATION_BACKWARD: return core::ContinuationDirection::kBackward;
    default:
      violations->push_back(UnknownEnum("continuation", continuation,
                                        "CONTINUATION_NONE, _FORWARD or _BACKWARD"));
      return core::ContinuationDirection::kNone;
  }
}

// "is 0; must be finite and > 0": the value and the rule, without the field.
std::string PlainDescription(const FieldViolation& v) {
  return "is " + v.value + "; must be " + v.requirement;
}

void CopyColumns(const core::SampleBlock& block, v1::SampleColumns* out) {
  AppendSamples(block, 0, block.size(), ChannelSelection{}, out);
}

void ToProto(const std::vector<core::Extremum>& in,
             google::protobuf::RepeatedPtrField<v1::Extremum>* envelope) {
  envelope->Reserve(static_cast<int>(in.size()));
  for (const core::Extremum& e : in) {
    v1::Extremum* x = envelope->Add();
    x->set_t_s(e.t_s);
    x->set_value(e.value);
    x->set_is_maximum(e.is_maximum);
  }
}

}  // namespace

core::SolverOptions FromProto(const v1::SolverOptions& s, const std::string& path,
                              std::vector<FieldViolation>* violations) {
  core::SolverOptions out;
  switch (s.kind()) {
    case v1::SOLVER_KIND_UNSPECIFIED:
    case v1::SOLVER_KIND_EXACT: out.kind = core::SolverKind::kExact; break;
    case v1::SOLVER_KIND_CVODE: out.kind = core::SolverKind::kCvode; break;
    default:
      violations->push_back(UnknownEnum(path + ".kind", s.kind(),
                                        "SOLVER_KIND_EXACT or SOLVER_KIND_CVODE"));
  }
  switch (s.cvode_method()) {
    case v1::CVODE_METHOD_UNSPECIFIED:
    case v1::CVODE_METHOD_ADAMS: out.cvode.method = core::CvodeMethod::kAdams; break;
    case v1::CVODE_METHOD_BDF: out.cvode.method = core::CvodeMethod::kBdf; break;
    default:
      violations->push_back(UnknownEnum(path + ".cvode_method", s.cvode_method(),
                                        "CVODE_METHOD_ADAMS or CVODE_METHOD_BDF"));
  }
  if (s.has_relative_tolerance()) out.cvode.relative_tolerance = s.relative_tolerance();
  if (s.has_absolute_tolerance_m()) out.cvode.absolute_tolerance_m = s.absolute_tolerance_m();
  return out;
}

// ---------------------------------------------------------------------------------
// proto -> core

core::SweepParameter FromProto(v1::SweepParameter parameter, const std::string& path,
                               std::vector<FieldViolation>* violations) {
  const std::string& name = v1::SweepParameter_Name(parameter);
  if (parameter != v1::SWEEP_PARAMETER_UNSPECIFIED && name.starts_with(kSweepParameterPrefix)) {
    if (auto p = core::SweepParameterFromString(LowerName(name.substr(kSweepParameterPrefix.size())))) {
      return *p;
    }
  }
  std::string names;
  for (const std::string& known : SweepParameterNames()) names += (names.empty() ? "" : ", ") + known;
  violations->push_back(UnknownEnum(path + ".parameter", parameter, "one of " + names));
  return core::SweepParameter::kLoadRatio;
}

core::SweepAxis FromProto(const v1::SweepAxis& axis, const std::string& path,
                          std::vector<FieldViolation>* violations) {
  core::SweepAxis out;
  out.parameter = FromProto(axis.parameter(), path, violations);
  out.values.assign(axis.values().begin(), axis.values().end());
  if (axis.has_range()) {
    out.range = core::LinearGrid{axis.range().start(), axis.range().stop(), axis.range().steps()};
  }
  return out;
}

ModelInputs FromProto(const v1::ModelSpec& spec) {
  std::vector<FieldViolation> violations;
  ModelInputs out;
  out.gear_pair = FromProto(spec.gear_pair());
  out.loading = FromProto(spec.loading());
  switch (spec.damping()) {
    case v1::DAMPING_LAW_UNSPECIFIED:
    case v1::DAMPING_LAW_NONLINEAR: out.damping_law = core::DampingLaw::kNonlinear; break;
    case v1::DAMPING_LAW_LINEAR: out.damping_law = core::DampingLaw::kLinear; break;
    default:
      violations.push_back(UnknownEnum("model.damping", spec.damping(),
                                       "DAMPING_LAW_NONLINEAR or DAMPING_LAW_LINEAR"));
  }
  out.initial_state = {spec.initial_state().x_m(), spec.initial_state().v_m_s()};
  out.solver = FromProto(spec.solver(), "model.solver", &violations);
  if (!violations.empty()) throw InvalidInputError(std::move(violations));
  return out;
}

ResolvedInputs ResolveModelSpec(const v1::ModelSpec& spec) {
  ResolvedInputs out;
  out.inputs = FromProto(spec);
  out.resolved = core::ResolveModel(out.inputs.gear_pair, out.inputs.loading,
                                    out.inputs.damping_law);
  core::RequireSolverSupports(out.resolved.model, out.inputs.solver);
  return out;
}

core::SteadyStateOptions ToSteadyStateOptions(const v1::SteadyOptions& options,
                                              const ModelInputs& inputs) {
  core::SteadyStateOptions out;
  out.solver = inputs.solver;
  out.initial_state = inputs.initial_state;
  if (options.has_max_periods()) out.max_periods = options.max_periods();
  if (options.has_max_multiplicity()) out.max_multiplicity = options.max_multiplicity();
  if (options.has_x_tolerance_m()) out.x_tolerance_m = options.x_tolerance_m();
  if (options.has_samples_per_period()) out.samples_per_period = options.samples_per_period();
  if (options.has_average_periods()) out.average_periods = options.average_periods();
  if (options.has_average_transient_periods()) {
    out.average_transient_periods = options.average_transient_periods();
  }
  switch (options.metrics_basis()) {
    case v1::METRICS_BASIS_UNSPECIFIED:
    case v1::METRICS_BASIS_PERIODIC: out.basis = core::MetricsBasis::kPeriodic; break;
    case v1::METRICS_BASIS_AVERAGED: out.basis = core::MetricsBasis::kAveraged; break;
    default:
      throw InvalidInputError({UnknownEnum("options.metrics_basis", options.metrics_basis(),
                                           "METRICS_BASIS_PERIODIC or METRICS_BASIS_AVERAGED")});
  }
  out.keep_orbit_samples = true;
  out.compute_envelopes = true;  // answered in OrbitDetail; sweeps fill the same cache
  return out;
}

core::SimulationOptions ToSimulationOptions(const v1::SimulateRequest& request,
                                            const ModelInputs& inputs,
                                            std::size_t default_chunk_samples) {
  core::SimulationOptions out;
  out.solver = inputs.solver;
  out.initial_state = inputs.initial_state;
  out.t_end_s = request.t_end_s();
  out.sample_dt_s = request.sample_dt_s();
  out.sample_times_s.assign(request.sample_times_s().begin(), request.sample_times_s().end());
  out.report_events = !request.omit_events();
  out.block_size =
      request.chunk_samples() == 0 ? default_chunk_samples : request.chunk_samples();
  if (request.has_ramp_to_frequency_hz()) out.ramp_to_frequency_hz = request.ramp_to_frequency_hz();
  return out;
}

ChannelSelection ToChannelSelection(const google::protobuf::RepeatedField<int>& channels) {
  if (channels.empty()) return ChannelSelection{};
  ChannelSelection out{false, false, false, false, false, false};
  std::vector<FieldViolation> violations;
  for (int i = 0; i < channels.size(); ++i) {
    switch (channels[i]) {
      case v1::CHANNEL_X: out.x = true; break;
      case v1::CHANNEL_V: out.v = true; break;
      case v1::CHANNEL_A: out.a = true; break;
      case v1::CHANNEL_DAMPING_FORCE: out.damping_force = true; break;
      case v1::CHANNEL_STIFFNESS_FORCE: out.stiffness_force = true; break;
      case v1::CHANNEL_REGION: out.region = true; break;
      default:
        violations.push_back(UnknownEnum("channels[" + std::to_string(i) + "]", channels[i],
                                         "one of CHANNEL_X .. CHANNEL_REGION"));
    }
  }
  if (!violations.empty()) throw InvalidInputError(std::move(violations));
  return out;
}

bool HasOuterAxis(const v1::SweepRequest& request) {
  const v1::SweepAxis& outer = request.outer();
  return outer.parameter() != v1::SWEEP_PARAMETER_UNSPECIFIED || !outer.values().empty() ||
         outer.has_range() || !outer.system_parameter().empty();
}

core::SweepSpec ToSweepSpec(const v1::SweepRequest& request, const ModelInputs& base) {
  std::vector<FieldViolation> violations;
  core::SweepSpec spec;
  spec.gear_pair = base.gear_pair;
  spec.loading = base.loading;
  spec.damping_law = base.damping_law;
  spec.steady = ToSteadyStateOptions(request.options(), base);
  spec.inner = FromProto(request.inner(), "inner", &violations);
  if (HasOuterAxis(request)) spec.outer = FromProto(request.outer(), "outer", &violations);
  spec.continuation = FromProto(request.continuation(), &violations);
  for (const v1::IndexRange& range : request.points()) {
    spec.points.push_back({range.begin(), range.end()});
  }
  if (!violations.empty()) throw InvalidInputError(std::move(violations));
  return spec;
}

// ---------------------------------------------------------------------------------
// core -> proto

v1::DampingLaw ToProto(core::DampingLaw law) {
  return law == core::DampingLaw::kLinear ? v1::DAMPING_LAW_LINEAR : v1::DAMPING_LAW_NONLINEAR;
}

v1::SolverKind ToProto(core::SolverKind kind) {
  return kind == core::SolverKind::kCvode ? v1::SOLVER_KIND_CVODE : v1::SOLVER_KIND_EXACT;
}

v1::ImpactStatus ToProto(core::ImpactStatus status) {
  switch (status) {
    case core::ImpactStatus::kNoContact: return v1::IMPACT_STATUS_NO_CONTACT;
    case core::ImpactStatus::kNonImpact: return v1::IMPACT_STATUS_NON_IMPACT;
    case core::ImpactStatus::kSingleSidedDriving: return v1::IMPACT_STATUS_SINGLE_SIDED_DRIVING;
    case core::ImpactStatus::kSingleSidedDriven: return v1::IMPACT_STATUS_SINGLE_SIDED_DRIVEN;
    case core::ImpactStatus::kDoubleSided: return v1::IMPACT_STATUS_DOUBLE_SIDED;
  }
  return v1::IMPACT_STATUS_UNSPECIFIED;
}

v1::SteadyOutcome ToProto(core::SteadyOutcome outcome) {
  switch (outcome) {
    case core::SteadyOutcome::kConverged: return v1::STEADY_OUTCOME_CONVERGED;
    case core::SteadyOutcome::kNotConverged: return v1::STEADY_OUTCOME_NOT_CONVERGED;
    case core::SteadyOutcome::kSolverFailure: return v1::STEADY_OUTCOME_SOLVER_FAILURE;
    case core::SteadyOutcome::kCancelled: return v1::STEADY_OUTCOME_CANCELLED;
  }
  return v1::STEADY_OUTCOME_UNSPECIFIED;
}

v1::RunOutcome ToProto(core::RunOutcome outcome) {
  switch (outcome) {
    case core::RunOutcome::kCompleted: return v1::RUN_OUTCOME_COMPLETED;
    case core::RunOutcome::kCancelled: return v1::RUN_OUTCOME_CANCELLED;
    case core::RunOutcome::kSolverFailure: return v1::RUN_OUTCOME_SOLVER_FAILURE;
  }
  return v1::RUN_OUTCOME_UNSPECIFIED;
}

v1::ContactSide ToProto(core::ContactSide side) {
  return side == core::ContactSide::kDriving ? v1::CONTACT_SIDE_DRIVING : v1::CONTACT_SIDE_DRIVEN;
}

void ToProto(const ResolvedInputs& r, v1::ResolvedModel* out) {
  const core::Model& m = r.resolved.model;
  out->set_mass_kg(m.mass_kg);
  out->set_half_backlash_m(m.half_backlash_m);
  out->set_stiffness_n_per_m(m.stiffness_n_per_m);
  out->set_damping_n_s_per_m(m.damping_n_s_per_m);
  out->set_mean_force_n(m.mean_force_n);
  out->set_force_amplitude_n(m.force_amplitude_n);
  out->set_omega_rad_s(m.omega_rad_s);
  out->set_phase_rad(m.phase_rad);
  out->set_damping(ToProto(m.damping_law));
  out->set_natural_frequency_rad_s(m.NaturalFrequency());
  out->set_period_s(m.Period());
  out->set_load_ratio(m.LoadRatio());
  out->set_linear_amplification(m.LinearAmplification());
  out->set_pinion_base_radius_m(r.resolved.pinion_base_radius_m);
  out->set_gear_base_radius_m(r.resolved.gear_base_radius_m);
  out->mutable_initial_state()->set_x_m(r.inputs.initial_state.x_m);
  out->mutable_initial_state()->set_v_m_s(r.inputs.initial_state.v_m_s);
  out->set_solver(ToProto(r.inputs.solver.kind));
  for (const core::ForceHarmonic& h : m.harmonics) {
    v1::Harmonic* x = out->add_harmonics();
    x->set_order(h.order);
    x->set_amplitude(h.amplitude_n);
    x->set_phase_rad(h.phase_rad);
  }
  out->set_free_flight_damping_n_s_per_m(m.DampingIn(core::Region::kFreeFlight));
  MeshWaveToProto(m, out);
}

void ToProto(const core::OrbitMetrics& m, v1::OrbitMetrics* out) {
  out->set_status(ToProto(m.status));
  out->set_orbit_duration_s(m.duration_s);
  out->set_entries_driving(m.entries_driving);
  out->set_entries_driven(m.entries_driven);
  out->mutable_impact_velocities_driving_m_s()->Assign(m.impact_velocities_driving_m_s.begin(),
                                                      m.impact_velocities_driving_m_s.end());
  out->mutable_impact_velocities_driven_m_s()->Assign(m.impact_velocities_driven_m_s.begin(),
                                                     m.impact_velocities_driven_m_s.end());
  out->set_fraction_driving_contact(m.fraction_driving_contact);
  out->set_fraction_free_flight(m.fraction_free_flight);
  out->set_fraction_driven_contact(m.fraction_driven_contact);
  out->set_x_max_m(m.x_max_m);
  out->set_x_min_m(m.x_min_m);
  out->set_a_max_m_s2(m.a_max_m_s2);
  out->set_a_min_m_s2(m.a_min_m_s2);
  out->set_x_rms_m(m.x_rms_m);
  out->set_a_rms_m_s2(m.a_rms_m_s2);
  out->set_peak_damping_force_n(m.peak_damping_force_n);
  out->set_peak_stiffness_force_n(m.peak_stiffness_force_n);
  out->set_grazing_margin_m(m.grazing_margin_m);
  out->set_impact_rate_driving_hz(m.impact_rate_driving_hz);
  out->set_impact_rate_driven_hz(m.impact_rate_driven_hz);
  out->set_impact_velocity_rms_m_s(m.impact_velocity_rms_m_s);
  out->set_impact_velocity_max_m_s(m.impact_velocity_max_m_s);
  out->set_impact_energy_rate_w(m.impact_energy_rate_w);
  out->set_input_power_w(m.input_power_w);
  out->set_dissipated_power_w(m.dissipated_power_w);
  out->set_rattle_index(m.rattle_index);
}

void ToProto(const core::ContactEvent& event, v1::ContactEvent* out) {
  out->set_t_s(event.t_s);
  out->set_side(ToProto(event.side));
  out->set_enter(event.transition == core::ContactTransition::kEnter);
  out->set_v_m_s(event.v_m_s);
}

void ToProto(const core::SolverStatistics& s, v1::SolverStatistics* out) {
  out->set_segments(s.segments);
  out->set_steps(s.steps);
  out->set_rhs_evaluations(s.rhs_evaluations);
  out->set_root_returns(s.root_returns);
}

void ToProto(const core::SimulationSummary& s, v1::SimulateSummary* out) {
  out->set_outcome(ToProto(s.outcome));
  out->set_message(s.message);
  out->set_t_reached_s(s.t_reached_s);
  out->mutable_final_state()->set_x_m(s.final_state.x_m);
  out->mutable_final_state()->set_v_m_s(s.final_state.v_m_s);
  out->set_samples(static_cast<std::uint64_t>(s.samples_written));
  out->set_events(static_cast<std::uint64_t>(s.events_written));
  ToProto(s.statistics, out->mutable_statistics());
  out->set_wall_time_s(s.wall_time_s);
}

void AppendSamples(const core::SampleBlock& block, std::size_t begin, std::size_t end,
                   const ChannelSelection& channels, v1::SampleColumns* out) {
  auto append = [begin, end](const std::vector<double>& column,
                             google::protobuf::RepeatedField<double>* field) {
    field->Add(column.begin() + static_cast<std::ptrdiff_t>(begin),
               column.begin() + static_cast<std::ptrdiff_t>(end));
  };
  append(block.t_s, out->mutable_t_s());
  if (channels.x) append(block.x_m, out->mutable_x_m());
  if (channels.v) append(block.v_m_s, out->mutable_v_m_s());
  if (channels.a) append(block.a_m_s2, out->mutable_a_m_s2());
  if (channels.damping_force) append(block.damping_force_n, out->mutable_damping_force_n());
  if (channels.stiffness_force) {
    append(block.stiffness_force_n, out->mutable_stiffness_force_n());
  }
  if (channels.region) {
    auto* region = out->mutable_region();
    region->Reserve(region->size() + static_cast<int>(end - begin));
    for (std::size_t i = begin; i < end; ++i) region->Add(block.region[i]);
  }
}

void ToProto(const core::SteadyStateResult& r, v1::SteadyResult* out) {
  out->set_outcome(ToProto(r.outcome));
  out->set_converged(r.converged());
  out->set_message(r.message);
  out->set_periods_to_converge(r.periods_to_converge);
  out->set_multiplicity(r.multiplicity);
  if (!r.poincare_points.empty()) {
    out->mutable_strobe()->set_x_m(r.poincare_points.back().x_m);
    out->mutable_strobe()->set_v_m_s(r.poincare_points.back().v_m_s);
  }
  for (const core::State& p : r.poincare_points) {
    out->add_strobe_cycle_x_m(p.x_m);
    out->add_strobe_cycle_v_m_s(p.v_m_s);
  }
  ToProto(r.metrics, out->mutable_metrics());
  ToProto(r.statistics, out->mutable_statistics());
  out->set_wall_time_s(r.wall_time_s);
  ToProto(r.floquet, out);
  out->set_metrics_basis(r.metrics_basis == core::MetricsBasis::kAveraged
                             ? v1::METRICS_BASIS_AVERAGED
                             : v1::METRICS_BASIS_PERIODIC);
  out->set_averaged_periods(r.averaged_periods);
  v1::MetricsUncertainty* u = out->mutable_uncertainty();
  u->set_impact_rate_driving_hz_uncertainty(r.uncertainty.impact_rate_driving_hz);
  u->set_impact_rate_driven_hz_uncertainty(r.uncertainty.impact_rate_driven_hz);
  u->set_impact_velocity_rms_m_s_uncertainty(r.uncertainty.impact_velocity_rms_m_s);
  u->set_impact_energy_rate_w_uncertainty(r.uncertainty.impact_energy_rate_w);
  u->set_input_power_w_uncertainty(r.uncertainty.input_power_w);
  u->set_dissipated_power_w_uncertainty(r.uncertainty.dissipated_power_w);
  u->set_rattle_index_uncertainty(r.uncertainty.rattle_index);
}

void ToProto(const core::SteadyStateResult& r, bool with_samples, v1::OrbitDetail* out) {
  ToProto(r.metrics.x_envelope, out->mutable_x_envelope());
  ToProto(r.metrics.a_envelope, out->mutable_a_envelope());
  for (const core::ContactEvent& e : r.orbit_events) ToProto(e, out->add_events());
  if (with_samples) CopyColumns(r.orbit, out->mutable_samples());
}

void ToProto(const std::vector<core::FieldViolation>& violations, v1::InvalidPoint* out) {
  for (const core::FieldViolation& v : violations) {
    v1::FieldViolation* f = out->add_violations();
    f->set_field(v.field);
    f->set_description(PlainDescription(v));
    f->set_derived(v.derived);
  }
}

v1::ModelSpec ToProto(const ModelInputs& inputs) {
  const core::GearPairSpec& g = inputs.gear_pair;
  const core::LoadingSpec& l = inputs.loading;
  v1::ModelSpec spec;
  v1::GearPair* gear_pair = spec.mutable_gear_pair();
  gear_pair->set_pinion_teeth(g.pinion_teeth);
  gear_pair->set_gear_teeth(g.gear_teeth);
  gear_pair->set_module_mm(g.module_mm);
  gear_pair->set_pressure_angle_deg(g.pressure_angle_deg);
  gear_pair->set_pinion_inertia_kg_m2(g.pinion_inertia_kg_m2);
  gear_pair->set_gear_inertia_kg_m2(g.gear_inertia_kg_m2);
  gear_pair->set_half_backlash_m(g.half_backlash_m);
  gear_pair->set_mesh_stiffness_n_per_m(g.mesh_stiffness_n_per_m);
  gear_pair->set_damping_ratio(g.damping_ratio);
  if (g.free_flight_damping_n_s_per_m) {
    gear_pair->set_free_flight_damping_n_s_per_m(*g.free_flight_damping_n_s_per_m);
  }
  if (g.mesh_cycle) MeshCycleToProto(*g.mesh_cycle, gear_pair->mutable_mesh_cycle());
  v1::Loading* loading = spec.mutable_loading();
  if (l.loose_gear) {
    v1::LooseGear* x = loading->mutable_loose_gear();
    x->set_shaft_speed_rpm(l.loose_gear->shaft_speed_rpm);
    x->set_firing_order(l.loose_gear->firing_order);
    HarmonicsToProto(l.loose_gear->acceleration_harmonics, x->mutable_acceleration_harmonics());
    x->set_excitation_scale(l.loose_gear->excitation_scale);
    x->set_drag_torque_nm(l.loose_gear->drag_torque_nm);
    x->set_viscous_drag_nm_s(l.loose_gear->viscous_drag_nm_s);
  } else if (l.torques) {
    v1::Torques* t = loading->mutable_torques();
    t->set_driving_mean_nm(l.torques->driving_mean_nm);
    t->set_driving_amplitude_nm(l.torques->driving_amplitude_nm);
    t->set_load_mean_nm(l.torques->load_mean_nm);
    t->set_load_amplitude_nm(l.torques->load_amplitude_nm);
  } else {
    v1::Forces* f = loading->mutable_forces();
    f->set_mean_force_n(l.mean_force_n);
    if (l.force_amplitude_n) {
      f->set_force_amplitude_n(*l.force_amplitude_n);
    } else {
      f->set_load_ratio(l.load_ratio.value_or(core::kDefaultLoadRatio));
    }
  }
  loading->set_frequency_hz(l.frequency_hz);
  loading->set_phase_rad(l.phase_rad);
  HarmonicsToProto(l.harmonics, loading->mutable_harmonics());
  spec.set_damping(ToProto(inputs.damping_law));
  spec.mutable_initial_state()->set_x_m(inputs.initial_state.x_m);
  spec.mutable_initial_state()->set_v_m_s(inputs.initial_state.v_m_s);
  v1::SolverOptions* solver = spec.mutable_solver();
  solver->set_kind(ToProto(inputs.solver.kind));
  solver->set_cvode_method(inputs.solver.cvode.method == core::CvodeMethod::kBdf
                               ? v1::CVODE_METHOD_BDF
                               : v1::CVODE_METHOD_ADAMS);
  solver->set_relative_tolerance(inputs.solver.cvode.relative_tolerance);
  solver->set_absolute_tolerance_m(inputs.solver.cvode.absolute_tolerance_m);
  return spec;
}

v1::ModelSpec DefaultModelSpec() { return ToProto(ModelInputs{}); }

v1::LooseGear DefaultLooseGear() {
  ModelInputs inputs;
  inputs.loading.loose_gear = core::LooseGearSpec{};
  return ToProto(inputs).loading().loose_gear();
}

v1::SteadyOptions DefaultSteadyOptions() {
  const core::SteadyStateOptions o;
  v1::SteadyOptions out;
  out.set_max_periods(o.max_periods);
  out.set_max_multiplicity(o.max_multiplicity);
  // 0 is core's "the solver's default"; the default solver's value is the useful one.
  out.set_x_tolerance_m(o.EffectiveTolerance());
  out.set_samples_per_period(o.samples_per_period);
  return out;
}

std::vector<std::string> SweepParameterNames() {
  std::vector<std::string> names;
  const google::protobuf::EnumDescriptor* type = v1::SweepParameter_descriptor();
  for (int i = 0; i < type->value_count(); ++i) {
    const std::string& name = type->value(i)->name();
    if (type->value(i)->number() == v1::SWEEP_PARAMETER_UNSPECIFIED) continue;
    names.push_back(LowerName(std::string_view(name).substr(kSweepParameterPrefix.size())));
  }
  return names;
}

// ---------------------------------------------------------------------------------
// Errors

std::vector<ProtoFieldViolation> ToProtoViolations(const core::InvalidInputError& error) {
  std::vector<ProtoFieldViolation> out;
  out.reserve(error.violations().size());
  for (const FieldViolation& v : error.violations()) {
    // BadRequest has no member for the derived quantity: it leads the description.
    out.push_back({v.field, v.derived.empty() ? PlainDescription(v)
                                              : v.derived + " " + PlainDescription(v)});
  }
  return out;
}

std::string DescribeViolations(const std::vector<ProtoFieldViolation>& violations) {
  std::string text = "invalid input: ";
  for (std::size_t i = 0; i < violations.size(); ++i) {
    if (i > 0) text += "; ";
    text += violations[i].field + " " + violations[i].description;
  }
  return text;
}

}  // namespace gearrattle::server
