#include "gearrattle/system_continuation.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <limits>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include "branch_tracer.h"
#include "system_branch.h"
#include "system_propagator.h"
#include "system_strobe.h"

namespace gearrattle::core {

void SystemContinuationSpec::CheckInto(ViolationCollector* v) const {
  if (parameter.IsInitialState()) {
    v->Add("continuation.system_parameter", ToString(parameter),
           "a parameter of the system (an initial state is a sweep's: a branch is the same "
           "orbit from every start)");
  }
  // The system at either end is checked whole by ContinueSystem; here only the numbers.
  const bool frequency = parameter.kind == SystemParameter::Kind::kFrequencyHz;
  for (const auto& [field, value] : {std::pair{"continuation.start", start},
                                     std::pair{"continuation.stop", stop}}) {
    if (frequency) {
      v->RequirePositive(field, value);
    } else {
      v->RequireFinite(field, value);
    }
  }
  if (std::isfinite(start) && std::isfinite(stop) && !(stop != start)) {
    v->Add("continuation.stop", FormatDouble(stop), "different from start");
  }
  v->RequireIntInRange("continuation.max_points", max_points, 1, 1000000);
  v->RequireInRange("continuation.initial_step", initial_step, 1e-9, 1.0, true);
  v->RequireInRange("continuation.max_step", max_step, 1e-9, 1.0, true);
  v->RequireInRange("continuation.min_step", min_step, 1e-15, 1e-2, true);
  steady.CheckInto(v, system.size());
}

void SystemShootingOptions::CheckInto(ViolationCollector* v, int coordinates) const {
  internal::CheckSystemStart(v, solver, guess_q, guess_v, coordinates);
  v->RequireIntInRange("options.multiplicity", multiplicity, 1, internal::kMaxShootingMultiplicity);
  v->RequireIntInRange("options.max_iterations", max_iterations, 1, 1000);
  v->RequireInRange("options.tolerance", tolerance, 1e-15, 1e-2, true);
}

SystemSteadyResult FindSystemPeriodicOrbit(const SystemModel& system,
                                           const SystemShootingOptions& options,
                                           const CancellationToken* cancel) {
  internal::ValidateSystemRun(system, options);
  const auto started = std::chrono::steady_clock::now();
  // The continuation's machinery at a fixed frequency: the parameter axis only scales.
  SystemContinuationSpec spec;
  spec.system = system;
  spec.steady.solver = options.solver;
  spec.start = system.forcing.frequency_hz;
  spec.stop = 2.0 * spec.start;
  auto propagator = internal::MakeSystemPropagator(system, options.solver);
  const SystemBranchCallback none = [](const SystemBranchPoint&) {};
  internal::SystemBranch branch(spec, options.multiplicity, SystemLengthScale(system),
                                internal::FastestNaturalRate(propagator->dynamics()), none);
  const int n = system.size();
  const Eigen::Index d = 2 * static_cast<Eigen::Index>(n);
  Eigen::VectorXd z(d);
  z << internal::SystemEntries(options.guess_q, n), internal::SystemEntries(options.guess_v, n);
  Eigen::VectorXd along = Eigen::VectorXd::Zero(d + 1);
  along(d) = 1.0;  // holds the frequency
  internal::CorrectorSettings settings = branch.corrector();
  settings.max_iterations = options.max_iterations;
  settings.residual_tolerance = options.tolerance;
  RunOutcome outcome = RunOutcome::kCompleted;
  const auto c = internal::CorrectOnBranch(&branch, branch.Scale(z, spec.start), along, settings,
                                           cancel, &outcome);
  SystemSteadyResult result;
  auto finish = [&]() {
    result.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return result;
  };
  if (!c) {
    result.outcome = outcome == RunOutcome::kCancelled      ? SteadyOutcome::kCancelled
                     : outcome == RunOutcome::kSolverFailure ? SteadyOutcome::kSolverFailure
                                                             : SteadyOutcome::kNotConverged;
    result.message = outcome == RunOutcome::kCompleted
                         ? "Newton did not converge within " +
                               std::to_string(options.max_iterations) +
                               " iterations from this guess"
                         : branch.failure();
    return finish();
  }
  internal::SystemBranch::Signature signature;
  outcome = branch.DescribeOrbit(c->y, &result, &signature, cancel);
  if (outcome != RunOutcome::kCompleted) {
    result = SystemSteadyResult{};
    result.outcome = outcome == RunOutcome::kCancelled ? SteadyOutcome::kCancelled
                                                       : SteadyOutcome::kSolverFailure;
    result.message = branch.failure();
    return finish();
  }
  result.periods_to_converge = c->iterations;
  return finish();
}

void ValidateSystemContinuation(const SystemContinuationSpec& spec) {
  ValidateSystem(spec.system);
  ViolationCollector violations;
  spec.CheckInto(&violations);
  violations.ThrowIfAny();
  for (const auto& [field, value] : {std::pair{"continuation.start", spec.start},
                                     std::pair{"continuation.stop", spec.stop}}) {
    if (const std::optional<std::string> why = internal::SystemInvalidAt(spec, value)) {
      violations.Add(field, FormatDouble(value), "a value where the system is valid: " + *why);
    }
  }
  violations.ThrowIfAny();
}

ContinuationSummary ContinueSystem(const SystemContinuationSpec& spec,
                                   const CancellationToken* cancel,
                                   const SystemBranchCallback& on_point) {
  ValidateSystemContinuation(spec);
  const auto started = std::chrono::steady_clock::now();
  auto finish = [&](ContinuationSummary summary) {
    summary.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return summary;
  };
  const SystemModel at_start = SystemAt(spec.system, spec.parameter, spec.start);
  const SystemSteadyResult first = SolveSystemSteadyState(at_start, spec.steady, cancel);
  if (!first.converged()) {
    ContinuationSummary summary;
    summary.end = first.outcome == SteadyOutcome::kCancelled ? BranchEnd::kCancelled
                                                             : BranchEnd::kNoStartingOrbit;
    summary.message = first.outcome == SteadyOutcome::kCancelled
                          ? first.message
                          : "no steady state at the start (" + first.message + ")";
    return finish(std::move(summary));
  }
  auto propagator = internal::MakeSystemPropagator(at_start, spec.steady.solver);
  internal::SystemBranch branch(spec, first.multiplicity, SystemLengthScale(spec.system),
                                internal::FastestNaturalRate(propagator->dynamics()), on_point);
  internal::BranchTracer<internal::SystemBranch, SystemContinuationSpec> tracer(
      &branch, spec, ToString(spec.parameter), cancel);
  const std::vector<double>& strobe = first.strobe_states.back();
  const Eigen::VectorXd z0 = Eigen::Map<const Eigen::VectorXd>(strobe.data(), branch.dimension());
  return finish(tracer.Run(branch.Scale(z0, spec.start)));
}

}  // namespace gearrattle::core
