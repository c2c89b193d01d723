#include "src/conversion.h"

#include <array>
#include <cmath>
#include <limits>
#include <utility>

namespace gearrattle::server {
namespace {

using core::FieldViolation;
using core::InvalidInputError;

// Enum values a newer client may send that this server does not know: proto3 keeps
// them as plain integers, so they must be rejected here rather than cast.
FieldViolation UnknownEnum(std::string field, int value, std::string allowed) {
  return {std::move(field), std::to_string(value), std::move(allowed)};
}

core::TorqueLoading FromProto(const v1::Torques& t) {
  core::TorqueLoading out;
  out.driving_mean_nm = t.driving_mean_nm();
  out.driving_amplitude_nm = t.driving_amplitude_nm();
  out.load_mean_nm = t.load_mean_nm();
  out.load_amplitude_nm = t.load_amplitude_nm();
  return out;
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
  return out;
}

core::LoadingSpec FromProto(const v1::Loading& l, std::vector<FieldViolation>* violations) {
  core::LoadingSpec out;
  if (l.has_mean_force_n()) out.mean_force_n = l.mean_force_n();
  switch (l.amplitude_case()) {
    case v1::Loading::kLoadRatio: out.load_ratio = l.load_ratio(); break;
    case v1::Loading::kForceAmplitudeN: out.force_amplitude_n = l.force_amplitude_n(); break;
    case v1::Loading::kTorques:
      out.torques = FromProto(l.torques());
      if (l.has_mean_force_n()) {
        violations->push_back({"model.loading.mean_force_n", core::FormatDouble(l.mean_force_n()),
                               "unset when torques are given (they fix F_m and F_p)"});
      }
      break;
    case v1::Loading::AMPLITUDE_NOT_SET: break;  // core applies kDefaultLoadRatio
  }
  if (l.has_frequency_hz()) out.frequency_hz = l.frequency_hz();
  if (l.has_phase_rad()) out.phase_rad = l.phase_rad();
  return out;
}

core::SolverOptions FromProto(const v1::SolverOptions& s,
                              std::vector<FieldViolation>* violations) {
  core::SolverOptions out;
  switch (s.kind()) {
    case v1::SOLVER_KIND_UNSPECIFIED:
    case v1::SOLVER_KIND_EXACT: out.kind = core::SolverKind::kExact; break;
    case v1::SOLVER_KIND_CVODE: out.kind = core::SolverKind::kCvode; break;
    default:
      violations->push_back(UnknownEnum("model.solver.kind", s.kind(),
                                        "SOLVER_KIND_EXACT or SOLVER_KIND_CVODE"));
  }
  switch (s.cvode_method()) {
    case v1::CVODE_METHOD_UNSPECIFIED:
    case v1::CVODE_METHOD_ADAMS: out.cvode.method = core::CvodeMethod::kAdams; break;
    case v1::CVODE_METHOD_BDF: out.cvode.method = core::CvodeMethod::kBdf; break;
    default:
      violations->push_back(UnknownEnum("model.solver.cvode_method", s.cvode_method(),
                                        "CVODE_METHOD_ADAMS or CVODE_METHOD_BDF"));
  }
  if (s.has_relative_tolerance()) out.cvode.relative_tolerance = s.relative_tolerance();
  if (s.has_absolute_tolerance_m()) out.cvode.absolute_tolerance_m = s.absolute_tolerance_m();
  return out;
}

bool IsForceParameter(core::SweepParameter p) {
  return p == core::SweepParameter::kLoadRatio || p == core::SweepParameter::kMeanForce ||
         p == core::SweepParameter::kForceAmplitude;
}

bool IsTeethParameter(core::SweepParameter p) {
  return p == core::SweepParameter::kPinionTeeth || p == core::SweepParameter::kGearTeeth;
}

std::string SweepParameterList() {
  std::string names;
  for (int i = 0; i <= static_cast<int>(core::SweepParameter::kGearTeeth); ++i) {
    if (i > 0) names += ", ";
    names += core::ToString(static_cast<core::SweepParameter>(i));
  }
  return names;
}

void CopyColumns(const core::SampleBlock& block, v1::SampleColumns* out) {
  AppendSamples(block, 0, block.size(), ChannelSelection{}, out);
}

// Prefix renames from core's field names to proto paths, most specific first. With
// keep_rest the remainder of the core name is appended ("gear_pair.x" ->
// "model.gear_pair.x"); without, the proto path is the closest field the API has.
struct PrefixRename {
  std::string_view core_prefix;
  std::string_view proto_prefix;
  bool keep_rest = true;
};
constexpr std::array<PrefixRename, 16> kPrefixRenames{{
    {"solver.cvode.method", "model.solver.cvode_method"},
    {"solver.cvode.relative_tolerance", "model.solver.relative_tolerance"},
    {"solver.cvode.absolute_tolerance_m", "model.solver.absolute_tolerance_m"},
    // Other CVODE settings are not in the API; the solver message is the closest.
    {"solver.cvode", "model.solver", false},
    {"solver", "model.solver"},
    {"gear_pair", "model.gear_pair"},
    {"loading", "model.loading"},
    {"initial_state", "model.initial_state"},
    {"steady", "options"},
    {"sweep.steady", "options"},
    {"sweep.inner", "inner"},
    {"sweep.outer", "outer"},
    {"block_size", "chunk_samples"},
    {"t_end_s", "t_end_s"},
    {"sample_dt_s", "sample_dt_s"},
    {"sample_times_s", "sample_times_s"},
}};

// True when `field` is `prefix` or continues it with '.' or '['.
bool HasFieldPrefix(std::string_view field, std::string_view prefix) {
  if (!field.starts_with(prefix)) return false;
  return field.size() == prefix.size() || field[prefix.size()] == '.' ||
         field[prefix.size()] == '[';
}

// core::ResolveModel reports range checks on derived quantities as
// "gear_pair (derived model.damping_n_s_per_m)"; the proto path is the gear pair and
// the derived name moves into the description.
constexpr std::string_view kDerivedPrefix = "gear_pair (derived ";

}  // namespace

// ---------------------------------------------------------------------------------
// proto -> core

ModelInputs FromProto(const v1::ModelSpec& spec) {
  std::vector<FieldViolation> violations;
  ModelInputs out;
  out.gear_pair = FromProto(spec.gear_pair());
  out.loading = FromProto(spec.loading(), &violations);
  switch (spec.damping()) {
    case v1::DAMPING_LAW_UNSPECIFIED:
    case v1::DAMPING_LAW_NONLINEAR: out.damping_law = core::DampingLaw::kNonlinear; break;
    case v1::DAMPING_LAW_LINEAR: out.damping_law = core::DampingLaw::kLinear; break;
    default:
      violations.push_back(UnknownEnum("model.damping", spec.damping(),
                                       "DAMPING_LAW_NONLINEAR or DAMPING_LAW_LINEAR"));
  }
  out.initial_state = {spec.initial_state().x_m(), spec.initial_state().v_m_s()};
  out.solver = FromProto(spec.solver(), &violations);
  if (!violations.empty()) throw InvalidInputError(std::move(violations));
  return out;
}

ResolvedInputs ResolveModelSpec(const v1::ModelSpec& spec) {
  ResolvedInputs out;
  out.inputs = FromProto(spec);
  out.resolved = core::ResolveModel(out.inputs.gear_pair, out.inputs.loading,
                                    out.inputs.damping_law);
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
  out.keep_orbit_samples = true;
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

bool HasAxis(const v1::SweepAxis& axis) {
  return !axis.parameter().empty() || !axis.values().empty();
}

core::SweepAxis ToSweepAxis(const v1::SweepAxis& axis, std::string_view path,
                            const ModelInputs& base) {
  const std::string prefix(path);
  std::vector<FieldViolation> violations;
  core::SweepAxis out;
  const auto parameter = core::SweepParameterFromString(axis.parameter());
  if (!parameter) {
    violations.push_back({prefix + ".parameter", "\"" + axis.parameter() + "\"",
                          "one of " + SweepParameterList()});
  } else {
    out.parameter = *parameter;
    if (IsForceParameter(*parameter) && base.loading.torques.has_value()) {
      violations.push_back({prefix + ".parameter", axis.parameter(),
                            "a parameter other than a force when the loading is given as "
                            "torques"});
    }
  }
  if (axis.values().empty()) {
    violations.push_back({prefix + ".values", "[]", "at least one value"});
  }
  for (int i = 0; i < axis.values().size(); ++i) {
    const double value = axis.values(i);
    const std::string field = prefix + ".values[" + std::to_string(i) + "]";
    if (!std::isfinite(value)) {
      violations.push_back({field, core::FormatDouble(value), "a finite number"});
      break;
    }
    if (parameter && IsTeethParameter(*parameter) && value != std::round(value)) {
      violations.push_back({field, core::FormatDouble(value), "an integer (a number of teeth)"});
      break;
    }
  }
  if (!violations.empty()) throw InvalidInputError(std::move(violations));
  out.values.assign(axis.values().begin(), axis.values().end());
  return out;
}

core::ContinuationDirection ToContinuation(v1::Continuation continuation) {
  switch (continuation) {
    case v1::CONTINUATION_NONE: return core::ContinuationDirection::kNone;
    case v1::CONTINUATION_FORWARD: return core::ContinuationDirection::kForward;
    case v1::CONTINUATION_BACKWARD: return core::ContinuationDirection::kBackward;
    default:
      throw InvalidInputError({UnknownEnum("continuation", continuation,
                                           "CONTINUATION_NONE, _FORWARD or _BACKWARD")});
  }
}

std::string CoreFieldOf(core::SweepParameter parameter) {
  const bool loading = parameter == core::SweepParameter::kLoadRatio ||
                       parameter == core::SweepParameter::kMeanForce ||
                       parameter == core::SweepParameter::kForceAmplitude ||
                       parameter == core::SweepParameter::kFrequencyHz ||
                       parameter == core::SweepParameter::kPhase;
  return std::string(loading ? "loading." : "gear_pair.") +
         std::string(core::ToString(parameter));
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
}

void ToProto(const core::OrbitMetrics& m, v1::OrbitMetrics* out) {
  out->set_status(ToProto(m.status));
  out->set_duration_s(m.duration_s);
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
  auto copy_envelope = [](const std::vector<core::Extremum>& in,
                          google::protobuf::RepeatedPtrField<v1::Extremum>* envelope) {
    envelope->Reserve(static_cast<int>(in.size()));
    for (const core::Extremum& e : in) {
      v1::Extremum* x = envelope->Add();
      x->set_t_s(e.t_s);
      x->set_value(e.value);
      x->set_is_maximum(e.is_maximum);
    }
  };
  copy_envelope(m.x_envelope, out->mutable_x_envelope());
  copy_envelope(m.a_envelope, out->mutable_a_envelope());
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

void ToProto(const core::State& state, v1::StrobePoint* out) {
  out->set_x_m(state.x_m);
  out->set_v_m_s(state.v_m_s);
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

void ToProto(const core::SteadyStateResult& r, v1::SteadyStateResponse* out) {
  out->set_outcome(ToProto(r.outcome));
  out->set_message(r.message);
  out->set_periods_to_converge(r.periods_to_converge);
  out->set_multiplicity(r.multiplicity);
  for (const core::State& p : r.poincare_points) ToProto(p, out->add_poincare_points());
  ToProto(r.metrics, out->mutable_metrics());
  CopyColumns(r.orbit, out->mutable_orbit());
  for (const core::ContactEvent& e : r.orbit_events) ToProto(e, out->add_orbit_events());
  ToProto(r.statistics, out->mutable_statistics());
  out->set_wall_time_s(r.wall_time_s);
}

v1::ModelSpec DefaultModelSpec() {
  const core::GearPairSpec g;
  const core::LoadingSpec l;
  const core::SolverOptions s;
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
  v1::Loading* loading = spec.mutable_loading();
  loading->set_mean_force_n(l.mean_force_n);
  loading->set_load_ratio(core::kDefaultLoadRatio);
  loading->set_frequency_hz(l.frequency_hz);
  loading->set_phase_rad(l.phase_rad);
  spec.set_damping(ToProto(core::DampingLaw::kNonlinear));
  spec.mutable_initial_state()->set_x_m(0.0);
  spec.mutable_initial_state()->set_v_m_s(0.0);
  v1::SolverOptions* solver = spec.mutable_solver();
  solver->set_kind(ToProto(s.kind));
  solver->set_cvode_method(s.cvode.method == core::CvodeMethod::kBdf ? v1::CVODE_METHOD_BDF
                                                                     : v1::CVODE_METHOD_ADAMS);
  solver->set_relative_tolerance(s.cvode.relative_tolerance);
  solver->set_absolute_tolerance_m(s.cvode.absolute_tolerance_m);
  return spec;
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

// ---------------------------------------------------------------------------------
// Errors

std::string ToProtoFieldPath(std::string_view field) {
  if (field.starts_with(kDerivedPrefix)) return "model.gear_pair";
  for (const PrefixRename& rename : kPrefixRenames) {
    if (HasFieldPrefix(field, rename.core_prefix)) {
      if (!rename.keep_rest) return std::string(rename.proto_prefix);
      return std::string(rename.proto_prefix) +
             std::string(field.substr(rename.core_prefix.size()));
    }
  }
  return std::string(field);  // a proto path already (conversion's own violations)
}

std::vector<ProtoFieldViolation> ToProtoViolations(const core::InvalidInputError& error,
                                                   const std::vector<FieldRename>& renames) {
  std::vector<ProtoFieldViolation> out;
  out.reserve(error.violations().size());
  for (const FieldViolation& v : error.violations()) {
    ProtoFieldViolation p;
    p.description = "is " + v.value + "; must be " + v.requirement;
    if (std::string_view(v.field).starts_with(kDerivedPrefix)) {
      // "gear_pair (derived model.x)" -> "derived model.x is ...".
      std::string_view derived = std::string_view(v.field).substr(kDerivedPrefix.size());
      if (derived.ends_with(')')) derived.remove_suffix(1);
      p.description = "derived " + std::string(derived) + " " + p.description;
    }
    p.field = ToProtoFieldPath(v.field);
    for (const FieldRename& rename : renames) {
      if (v.field == rename.core_field) p.field = rename.proto_path;
    }
    out.push_back(std::move(p));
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
