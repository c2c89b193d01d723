// Coupled systems: SystemSpec <-> core::SystemModel and the system's steady result.
// Nothing is checked here beyond enum values: core::ValidateSystem and
// SystemSteadyOptions::CheckInto name every bad field by its proto path.
#include <complex>
#include <utility>

#include "src/conversion.h"

namespace gearrattle::server {
namespace {

std::vector<double> Numbers(const google::protobuf::RepeatedField<double>& values) {
  return {values.begin(), values.end()};
}

core::SystemModel::Matrix MatrixFromProto(
    const google::protobuf::RepeatedPtrField<v1::MatrixRow>& rows) {
  core::SystemModel::Matrix out;
  out.reserve(static_cast<std::size_t>(rows.size()));
  for (const v1::MatrixRow& row : rows) out.push_back(Numbers(row.values()));
  return out;
}

// The spec's solver (its violations thrown) and start state, into options of any kind
// (the shooting's start is its guess).
template <typename Options>
Options WithSystemStart(const v1::SystemSpec& spec, std::vector<double> Options::*q,
                        std::vector<double> Options::*v) {
  std::vector<core::FieldViolation> violations;
  Options out;
  out.solver = FromProto(spec.solver(), "system.solver", &violations);
  if (!violations.empty()) throw core::InvalidInputError(std::move(violations));
  out.*q = Numbers(spec.initial_state().q());
  out.*v = Numbers(spec.initial_state().v());
  return out;
}

}  // namespace

core::SystemModel FromProto(const v1::SystemSpec& spec) {
  core::SystemModel out;
  out.coordinates.assign(spec.coordinates().begin(), spec.coordinates().end());
  out.mass = MatrixFromProto(spec.mass());
  out.stiffness = MatrixFromProto(spec.stiffness());
  out.damping = MatrixFromProto(spec.damping());
  for (const v1::SystemClearance& c : spec.clearances()) {
    core::ClearanceSpec element;
    element.name = c.name();
    element.direction = Numbers(c.direction());
    if (c.has_upper()) element.upper = c.upper();
    if (c.has_lower()) element.lower = c.lower();
    element.stiffness = c.stiffness();
    element.damping = c.damping();
    out.clearances.push_back(std::move(element));
  }
  out.forcing.frequency_hz = spec.forcing().frequency_hz();
  out.forcing.mean = Numbers(spec.forcing().mean());
  for (const v1::SystemHarmonic& h : spec.forcing().harmonics()) {
    out.forcing.harmonics.push_back({h.order(), Numbers(h.amplitude()), Numbers(h.phase_rad())});
  }
  return out;
}

core::SystemSteadyOptions ToSystemSteadyOptions(const v1::SteadyOptions& options,
                                                const v1::SystemSpec& spec) {
  auto out = WithSystemStart<core::SystemSteadyOptions>(spec, &core::SystemSteadyOptions::initial_q, &core::SystemSteadyOptions::initial_v);
  if (options.has_max_periods()) out.max_periods = options.max_periods();
  if (options.has_max_multiplicity()) out.max_multiplicity = options.max_multiplicity();
  if (options.has_x_tolerance_m()) out.tolerance = options.x_tolerance_m();
  if (options.has_average_periods()) out.average_periods = options.average_periods();
  return out;
}

core::SystemSimulationOptions ToSystemSimulationOptions(const v1::SimulateRequest& request,
                                                        std::size_t default_chunk_samples) {
  const v1::SystemSpec& spec = request.system();
  auto out = WithSystemStart<core::SystemSimulationOptions>(spec, &core::SystemSimulationOptions::initial_q, &core::SystemSimulationOptions::initial_v);
  out.t_end_s = request.t_end_s();
  out.sample_dt_s = request.sample_dt_s();
  out.sample_times_s = Numbers(request.sample_times_s());
  out.report_events = !request.omit_events();
  out.block_size =
      request.chunk_samples() == 0 ? default_chunk_samples : request.chunk_samples();
  return out;
}

core::SystemParameter SystemParameterFromProto(v1::SweepParameter parameter,
                                               const std::string& path,
                                               const core::SystemModel& system,
                                               const std::string& prefix,
                                               core::ViolationCollector* violations) {
  if (!path.empty()) {
    if (parameter != v1::SWEEP_PARAMETER_UNSPECIFIED) {
      violations->Add(prefix + ".parameter", v1::SweepParameter_Name(parameter),
                      "unset when " + prefix + ".system_parameter is given");
    }
    try {
      return core::ParseSystemParameter(path, system, prefix + ".system_parameter");
    } catch (const core::InvalidInputError& error) {
      violations->Append(error.violations());
      return {};
    }
  }
  switch (parameter) {
    case v1::SWEEP_PARAMETER_FREQUENCY_HZ: return core::SystemParameter::FrequencyHz();
    case v1::SWEEP_PARAMETER_EXCITATION_SCALE: return core::SystemParameter::ExcitationScale();
    default:
      violations->Add(prefix + ".parameter", v1::SweepParameter_Name(parameter),
                      "SWEEP_PARAMETER_FREQUENCY_HZ or SWEEP_PARAMETER_EXCITATION_SCALE for a "
                      "system, or a path in " + prefix + ".system_parameter");
      return {};
  }
}

core::SweepAxis SystemAxisValues(const v1::SweepAxis& axis) {
  core::SweepAxis out;
  out.values.assign(axis.values().begin(), axis.values().end());
  if (axis.has_range()) {
    out.range = core::LinearGrid{axis.range().start(), axis.range().stop(), axis.range().steps()};
  }
  return out;
}

core::SystemContinuationSpec ToSystemContinuationSpec(const v1::ContinueRequest& request) {
  const v1::ContinuationOptions& c = request.continuation();
  core::SystemContinuationSpec spec;
  spec.system = FromProto(request.system());
  spec.steady = ToSystemSteadyOptions(request.options(), request.system());
  core::ViolationCollector violations;
  spec.parameter = SystemParameterFromProto(c.parameter(), c.system_parameter(), spec.system,
                                            "continuation", &violations);
  violations.ThrowIfAny();
  spec.start = c.start();
  spec.stop = c.stop();
  if (c.has_max_points()) spec.max_points = c.max_points();
  if (c.has_initial_step()) spec.initial_step = c.initial_step();
  if (c.has_max_step()) spec.max_step = c.max_step();
  if (c.has_min_step()) spec.min_step = c.min_step();
  return spec;
}

core::SystemShootingOptions ToSystemShootingOptions(const v1::ShootingOptions& options,
                                                    const v1::SystemSpec& spec) {
  auto out = WithSystemStart<core::SystemShootingOptions>(spec, &core::SystemShootingOptions::guess_q, &core::SystemShootingOptions::guess_v);
  if (options.has_multiplicity()) out.multiplicity = options.multiplicity();
  if (options.has_max_iterations()) out.max_iterations = options.max_iterations();
  if (options.has_tolerance()) out.tolerance = options.tolerance();
  return out;
}

void ToProto(const core::SystemBranchPoint& point, v1::BranchPoint* out) {
  out->set_index(point.index);
  out->set_value(point.value);
  out->set_event(ToProto(point.event));
  ToProto(point.orbit, out->mutable_system_orbit());
  if (point.doubled_branch_start) {
    out->mutable_doubled_branch_system_start()->Assign(point.doubled_branch_start->begin(),
                                                       point.doubled_branch_start->end());
    out->set_doubled_branch_value(point.doubled_branch_value);
  }
}

core::SystemLyapunovOptions ToSystemLyapunovOptions(const v1::LyapunovOptions& options,
                                                    const v1::SystemSpec& spec,
                                                    const core::SystemLyapunovOptions& defaults) {
  auto out = WithSystemStart<core::SystemLyapunovOptions>(spec, &core::SystemLyapunovOptions::initial_q, &core::SystemLyapunovOptions::initial_v);
  out.transient_periods = defaults.transient_periods;
  out.periods = defaults.periods;
  out.max_multiplicity = defaults.max_multiplicity;
  out.strobe_points = defaults.strobe_points;
  if (options.has_transient_periods()) out.transient_periods = options.transient_periods();
  if (options.has_periods()) out.periods = options.periods();
  if (options.has_max_multiplicity()) out.max_multiplicity = options.max_multiplicity();
  if (options.has_strobe_points()) out.strobe_points = options.strobe_points();
  return out;
}

void ToProto(const core::SystemLyapunovResult& r, v1::AttractorResult* out) {
  AttractorCommonToProto(r, out);
  out->mutable_final_system_state()->Assign(r.final_state.begin(), r.final_state.end());
  for (const std::vector<double>& state : r.strobe_states) {
    out->add_system_strobe_states()->mutable_values()->Add(state.begin(), state.end());
  }
}

void ToProto(const core::SystemSteadyResult& r, v1::SystemSteadyResult* out) {
  out->set_outcome(ToProto(r.outcome));
  out->set_converged(r.converged());
  out->set_message(r.message);
  out->set_periods_to_converge(r.periods_to_converge);
  out->set_multiplicity(r.multiplicity);
  if (!r.strobe_states.empty()) {
    for (const double x : r.strobe_states.back()) out->add_strobe_state(x);
  }
  for (const std::vector<double>& state : r.strobe_states) {
    out->add_strobe_cycle()->mutable_values()->Add(state.begin(), state.end());
  }
  out->set_duration_s(r.duration_s);
  for (const core::CoordinateMetrics& c : r.coordinates) {
    v1::SystemCoordinateResult* m = out->add_coordinates();
    m->set_name(c.name);
    m->set_max(c.max);
    m->set_min(c.min);
    m->set_rms(c.rms);
    m->mutable_fourier_amplitudes()->Add(c.fourier_amplitudes.begin(),
                                         c.fourier_amplitudes.end());
    for (const std::complex<double>& q : c.fourier_coefficients) {
      m->add_fourier_real(q.real());
      m->add_fourier_imag(q.imag());
    }
    m->set_velocity_rms(c.velocity_rms);
    m->set_velocity_max(c.velocity_max);
    m->set_velocity_min(c.velocity_min);
  }
  for (const core::ClearanceMetrics& c : r.clearances) {
    v1::SystemClearanceResult* m = out->add_clearances();
    m->set_name(c.name);
    m->set_entries_upper(c.entries_upper);
    m->set_entries_lower(c.entries_lower);
    m->set_contact_fraction_upper(c.contact_fraction_upper);
    m->set_contact_fraction_lower(c.contact_fraction_lower);
    m->set_impact_rate_hz(c.impact_rate_hz);
    m->set_impact_velocity_rms(c.impact_velocity_rms);
    m->set_impact_velocity_max(c.impact_velocity_max);
    m->set_dissipated_power_w(c.dissipated_power_w);
  }
  out->set_input_power_w(r.input_power_w);
  out->set_dissipated_power_w(r.dissipated_power_w);
  out->set_grazing_margin(r.grazing_margin);
  for (const core::SystemMultiplier& mu : r.floquet.multipliers) {
    v1::FloquetMultiplier* m = out->add_floquet_multipliers();
    m->set_re(mu.re);
    m->set_im(mu.im);
    out->add_floquet_log_moduli(mu.log_modulus);
  }
  out->set_stable(r.floquet.stable);
  out->set_grazing(r.floquet.grazing);
  ToProto(r.statistics, out->mutable_statistics());
  out->set_wall_time_s(r.wall_time_s);
  out->set_averaged_periods(r.averaged_periods);
}

void AppendSystemSamples(const core::SystemSampleBlock& block, std::size_t begin,
                         std::size_t end, const ChannelSelection& channels,
                         v1::SystemSampleColumns* out) {
  const auto rows = [](std::size_t index, int width) {
    return static_cast<std::ptrdiff_t>(index) * width;
  };
  const auto append = [&](const std::vector<double>& column, int width,
                          google::protobuf::RepeatedField<double>* field) {
    field->Add(column.begin() + rows(begin, width), column.begin() + rows(end, width));
  };
  append(block.t_s, 1, out->mutable_t_s());
  if (channels.x) append(block.q, block.coordinates, out->mutable_q());
  if (channels.v) append(block.v, block.coordinates, out->mutable_v());
  if (channels.a) append(block.a, block.coordinates, out->mutable_a());
  if (channels.region) {
    for (auto c = block.contact.begin() + rows(begin, block.clearances);
         c != block.contact.begin() + rows(end, block.clearances); ++c) {
      out->add_contact(static_cast<int>(*c));
    }
  }
}

void ToProto(const core::ClearanceEvent& event, v1::SystemClearanceEvent* out) {
  out->set_t_s(event.t_s);
  out->set_clearance(event.clearance);
  out->set_upper(event.upper);
  out->set_enter(event.transition == core::ContactTransition::kEnter);
  out->set_gap_rate(event.gap_rate);
}

void ToProto(const core::SystemSimulationSummary& s, v1::SimulateSummary* out) {
  out->set_outcome(ToProto(s.outcome));
  out->set_message(s.message);
  out->set_t_reached_s(s.t_reached_s);
  out->mutable_final_system_state()->Add(s.final_q.begin(), s.final_q.end());
  out->mutable_final_system_state()->Add(s.final_v.begin(), s.final_v.end());
  out->set_samples(static_cast<std::uint64_t>(s.samples_written));
  out->set_events(static_cast<std::uint64_t>(s.events_written));
  ToProto(s.statistics, out->mutable_statistics());
  out->set_wall_time_s(s.wall_time_s);
}

}  // namespace gearrattle::server
