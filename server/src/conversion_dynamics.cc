// conversion.h, for the nonlinear-dynamics requests: shooting, continuation, Lyapunov
// exponents and bifurcation diagrams. Kept apart from conversion.cc only for size.
#include <cmath>

#include "src/conversion.h"

namespace gearrattle::server {
namespace {

using core::FieldViolation;
using core::InvalidInputError;

core::DiagramDirection FromProto(v1::DiagramDirection direction,
                                 std::vector<FieldViolation>* violations) {
  switch (direction) {
    case v1::DIAGRAM_DIRECTION_UNSPECIFIED:
    case v1::DIAGRAM_DIRECTION_UP: return core::DiagramDirection::kUp;
    case v1::DIAGRAM_DIRECTION_DOWN: return core::DiagramDirection::kDown;
    case v1::DIAGRAM_DIRECTION_BOTH: return core::DiagramDirection::kBoth;
    default:
      violations->push_back({"direction", std::to_string(static_cast<int>(direction)),
                             "DIAGRAM_DIRECTION_UP, _DOWN or _BOTH", ""});
      return core::DiagramDirection::kUp;
  }
}


v1::BranchEnd ToProto(core::BranchEnd end) {
  switch (end) {
    case core::BranchEnd::kLeftInterval: return v1::BRANCH_END_LEFT_INTERVAL;
    case core::BranchEnd::kMaxPoints: return v1::BRANCH_END_MAX_POINTS;
    case core::BranchEnd::kStepTooSmall: return v1::BRANCH_END_STEP_TOO_SMALL;
    case core::BranchEnd::kNoStartingOrbit: return v1::BRANCH_END_NO_STARTING_ORBIT;
    case core::BranchEnd::kCancelled: return v1::BRANCH_END_CANCELLED;
    case core::BranchEnd::kSolverFailure: return v1::BRANCH_END_SOLVER_FAILURE;
  }
  return v1::BRANCH_END_UNSPECIFIED;
}


void ToProto(const core::State& state, v1::StrobePoint* out) {
  out->set_x_m(state.x_m);
  out->set_v_m_s(state.v_m_s);
}

}  // namespace

v1::BranchEvent ToProto(core::BranchEvent event) {
  switch (event) {
    case core::BranchEvent::kNone: return v1::BRANCH_EVENT_NONE;
    case core::BranchEvent::kFold: return v1::BRANCH_EVENT_FOLD;
    case core::BranchEvent::kPeriodDoubling: return v1::BRANCH_EVENT_PERIOD_DOUBLING;
    case core::BranchEvent::kNeimarkSacker: return v1::BRANCH_EVENT_NEIMARK_SACKER;
    case core::BranchEvent::kGrazing: return v1::BRANCH_EVENT_GRAZING;
  }
  return v1::BRANCH_EVENT_NONE;
}

v1::AttractorVerdict ToProto(core::AttractorVerdict verdict) {
  switch (verdict) {
    case core::AttractorVerdict::kPeriodic: return v1::ATTRACTOR_VERDICT_PERIODIC;
    case core::AttractorVerdict::kQuasiPeriodic: return v1::ATTRACTOR_VERDICT_QUASI_PERIODIC;
    case core::AttractorVerdict::kChaotic: return v1::ATTRACTOR_VERDICT_CHAOTIC;
    case core::AttractorVerdict::kNotSettled: return v1::ATTRACTOR_VERDICT_NOT_SETTLED;
  }
  return v1::ATTRACTOR_VERDICT_UNSPECIFIED;
}

core::ShootingOptions ToShootingOptions(const v1::ShootingOptions& options,
                                        const ModelInputs& inputs) {
  core::ShootingOptions out;
  out.solver = inputs.solver;
  out.guess = inputs.initial_state;
  if (options.has_multiplicity()) out.multiplicity = options.multiplicity();
  if (options.has_max_iterations()) out.max_iterations = options.max_iterations();
  if (options.has_tolerance()) out.tolerance = options.tolerance();
  if (options.has_samples_per_period()) out.samples_per_period = options.samples_per_period();
  out.keep_orbit_samples = true;  // stored whole, like a steady state
  out.compute_envelopes = true;   // answered in OrbitDetail, like a steady state
  return out;
}

core::ContinuationSpec ToContinuationSpec(const v1::ContinueRequest& request,
                                          const ModelInputs& base) {
  std::vector<FieldViolation> violations;
  const v1::ContinuationOptions& c = request.continuation();
  core::ContinuationSpec spec;
  spec.gear_pair = base.gear_pair;
  spec.loading = base.loading;
  spec.damping_law = base.damping_law;
  spec.steady = ToSteadyStateOptions(request.options(), base);
  spec.steady.keep_orbit_samples = false;  // branch points carry the metrics, not samples
  spec.steady.compute_envelopes = false;   // nor the envelopes; branches are not cached
  spec.parameter = FromProto(c.parameter(), "continuation", &violations);
  spec.start = c.start();
  spec.stop = c.stop();
  if (c.has_max_points()) spec.max_points = c.max_points();
  if (c.has_initial_step()) spec.initial_step = c.initial_step();
  if (c.has_max_step()) spec.max_step = c.max_step();
  if (c.has_min_step()) spec.min_step = c.min_step();
  if (!violations.empty()) throw InvalidInputError(std::move(violations));
  return spec;
}

core::LyapunovOptions ToLyapunovOptions(const v1::LyapunovOptions& options,
                                        const ModelInputs& inputs,
                                        const core::LyapunovOptions& defaults) {
  core::LyapunovOptions out = defaults;
  out.solver = inputs.solver;
  out.initial_state = inputs.initial_state;
  if (options.has_transient_periods()) out.transient_periods = options.transient_periods();
  if (options.has_periods()) out.periods = options.periods();
  if (options.has_strobe_points()) out.strobe_points = options.strobe_points();
  if (options.has_max_multiplicity()) out.max_multiplicity = options.max_multiplicity();
  return out;
}

core::BifurcationSpec ToBifurcationSpec(const v1::BifurcationRequest& request,
                                        const ModelInputs& base) {
  std::vector<FieldViolation> violations;
  core::BifurcationSpec spec;
  spec.sweep.gear_pair = base.gear_pair;
  spec.sweep.loading = base.loading;
  spec.sweep.damping_law = base.damping_law;
  spec.sweep.steady.solver = base.solver;
  spec.sweep.steady.initial_state = base.initial_state;
  spec.sweep.inner = FromProto(request.axis(), "axis", &violations);
  spec.direction = FromProto(request.direction(), &violations);
  spec.attractor = ToLyapunovOptions(request.options(), base, core::DefaultDiagramAttractor());
  if (!violations.empty()) throw InvalidInputError(std::move(violations));
  return spec;
}

core::SystemBifurcationSpec ToSystemBifurcationSpec(const v1::BifurcationRequest& request) {
  std::vector<FieldViolation> violations;
  core::SystemBifurcationSpec spec;
  spec.system = FromProto(request.system());
  core::ViolationCollector v;
  spec.parameter = SystemParameterFromProto(request.axis().parameter(),
                                            request.axis().system_parameter(), spec.system,
                                            "axis", &v);
  violations = v.violations();
  spec.axis = SystemAxisValues(request.axis());
  spec.direction = FromProto(request.direction(), &violations);
  spec.attractor = ToSystemLyapunovOptions(request.options(), request.system(),
                                           core::DefaultSystemDiagramAttractor());
  if (!violations.empty()) throw InvalidInputError(std::move(violations));
  return spec;
}

void ToProto(const core::FloquetAnalysis& floquet, v1::SteadyResult* out) {
  if (!floquet.computed) return;
  for (const core::FloquetMultiplier& mu : floquet.multipliers) {
    v1::FloquetMultiplier* m = out->add_floquet_multipliers();
    m->set_re(mu.re);
    m->set_im(mu.im);
    out->add_floquet_log_moduli(mu.log_modulus);
  }
  out->set_stable(floquet.stable);
  out->set_grazing(floquet.grazing);
}

void ToProto(const core::BranchPoint& point, v1::BranchPoint* out) {
  out->set_index(point.index);
  out->set_value(point.value);
  out->set_event(ToProto(point.event));
  ToProto(point.orbit, out->mutable_orbit());
  if (point.doubled_branch_start) {
    ToProto(*point.doubled_branch_start, out->mutable_doubled_branch_start());
    out->set_doubled_branch_value(point.doubled_branch_value);
  }
}

void ToProto(const core::ContinuationSummary& summary, v1::BranchSummary* out) {
  out->set_end(ToProto(summary.end));
  out->set_message(summary.message);
  out->set_points(summary.points);
  out->set_multiplicity(summary.multiplicity);
  out->set_wall_time_s(summary.wall_time_s);
}

void ToProto(const core::LyapunovResult& r, v1::AttractorResult* out) {
  AttractorCommonToProto(r, out);
  out->set_contact_fraction(r.contact_fraction);
  for (const core::State& s : r.strobe_points) {
    out->add_strobe_x_m(s.x_m);
    out->add_strobe_v_m_s(s.v_m_s);
  }
  ToProto(r.final_state, out->mutable_final_state());
}

v1::DiagramDirection ToProto(core::DiagramDirection direction) {
  switch (direction) {
    case core::DiagramDirection::kUp: return v1::DIAGRAM_DIRECTION_UP;
    case core::DiagramDirection::kDown: return v1::DIAGRAM_DIRECTION_DOWN;
    case core::DiagramDirection::kBoth: return v1::DIAGRAM_DIRECTION_BOTH;
  }
  return v1::DIAGRAM_DIRECTION_UNSPECIFIED;
}

v1::ShootingOptions DefaultShootingOptions() {
  const core::ShootingOptions o;
  v1::ShootingOptions out;
  out.set_multiplicity(o.multiplicity);
  out.set_max_iterations(o.max_iterations);
  out.set_tolerance(o.tolerance);
  out.set_samples_per_period(o.samples_per_period);
  return out;
}

v1::ContinuationOptions DefaultContinuationOptions() {
  const core::ContinuationSpec o;
  v1::ContinuationOptions out;
  out.set_max_points(o.max_points);
  out.set_initial_step(o.initial_step);
  out.set_max_step(o.max_step);
  out.set_min_step(o.min_step);
  return out;
}

namespace {

v1::LyapunovOptions ToProto(const core::LyapunovOptions& o) {
  v1::LyapunovOptions out;
  out.set_transient_periods(o.transient_periods);
  out.set_periods(o.periods);
  out.set_strobe_points(o.strobe_points);
  out.set_max_multiplicity(o.max_multiplicity);
  return out;
}

}  // namespace

v1::LyapunovOptions DefaultLyapunovOptions() { return ToProto(core::LyapunovOptions{}); }

v1::LyapunovOptions DefaultDiagramOptions() { return ToProto(core::DefaultDiagramAttractor()); }

}  // namespace gearrattle::server
