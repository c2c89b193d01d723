#include "gearrattle/continuation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "branch_tracer.h"
#include "gear_pair_branch.h"
#include "gearrattle/model.h"

namespace gearrattle::core {
namespace {

bool IsContinuous(SweepParameter p) {
  return !IsIntegerParameter(p) && GroupOf(p) != ParameterGroup::kInitialState;
}

}  // namespace

std::string_view ToString(BranchEvent event) {
  switch (event) {
    case BranchEvent::kNone: return "none";
    case BranchEvent::kFold: return "fold";
    case BranchEvent::kPeriodDoubling: return "period_doubling";
    case BranchEvent::kNeimarkSacker: return "neimark_sacker";
    case BranchEvent::kGrazing: return "grazing";
  }
  return "unknown";
}

std::string_view ToString(BranchEnd end) {
  switch (end) {
    case BranchEnd::kLeftInterval: return "left_interval";
    case BranchEnd::kMaxPoints: return "max_points";
    case BranchEnd::kStepTooSmall: return "step_too_small";
    case BranchEnd::kNoStartingOrbit: return "no_starting_orbit";
    case BranchEnd::kCancelled: return "cancelled";
    case BranchEnd::kSolverFailure: return "solver_failure";
  }
  return "unknown";
}

void ContinuationSpec::CheckInto(ViolationCollector* v) const {
  if (!IsContinuous(parameter)) {
    v->Add("continuation.parameter", std::string(ToString(parameter)),
           "a continuous model input (not a number of teeth, not the initial state)");
  }
  if (const std::optional<std::string> conflict = FormConflict(parameter, loading)) {
    v->Add("continuation.parameter", std::string(ToString(parameter)), *conflict);
  }
  v->RequireFinite("continuation.start", start);
  if (v->RequireFinite("continuation.stop", stop) && std::isfinite(start) && !(stop != start)) {
    v->Add("continuation.stop", FormatDouble(stop), "different from start");
  }
  v->RequireIntInRange("continuation.max_points", max_points, 1, 1000000);
  v->RequireInRange("continuation.initial_step", initial_step, 1e-9, 1.0, true);
  v->RequireInRange("continuation.max_step", max_step, 1e-9, 1.0, true);
  v->RequireInRange("continuation.min_step", min_step, 1e-15, 1e-2, true);
  steady.CheckInto(v);
}

namespace {

// The branch from the steady state at spec.start (its multiplicity is the branch's).
ContinuationSummary Trace(const ContinuationSpec& spec, const CancellationToken* cancel,
                          const BranchCallback& on_point) {
  ModelInputSpecs specs{spec.gear_pair, spec.loading, spec.steady.initial_state};
  ApplySweepValue(spec.parameter, spec.start, &specs);
  const Model start_model = ResolveModel(specs.gear_pair, specs.loading, spec.damping_law).model;
  SteadyStateOptions options = spec.steady;
  options.keep_orbit_samples = false;
  const SteadyStateResult steady = SolveSteadyState(start_model, options, cancel);
  if (!steady.converged()) {
    ContinuationSummary summary;
    summary.end = steady.outcome == SteadyOutcome::kCancelled ? BranchEnd::kCancelled
                                                              : BranchEnd::kNoStartingOrbit;
    summary.message = "no periodic orbit at the start (" + std::string(ToString(steady.outcome)) +
                      "): the motion there may not be periodic; see the Lyapunov exponents";
    return summary;
  }
  internal::GearPairBranch branch(spec, steady.multiplicity, start_model, on_point);
  internal::BranchTracer<internal::GearPairBranch, ContinuationSpec> tracer(
      &branch, spec, std::string(ToString(spec.parameter)), cancel);
  return tracer.Run(branch.Scale(steady.poincare_points.back(), spec.start));
}

}  // namespace

ContinuationSummary Continue(const ContinuationSpec& spec, const CancellationToken* cancel,
                             const BranchCallback& on_point) {
  ViolationCollector violations;
  spec.CheckInto(&violations);
  violations.ThrowIfAny();
  const auto started = std::chrono::steady_clock::now();
  ContinuationSummary summary = Trace(spec, cancel, on_point);
  summary.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace gearrattle::core
