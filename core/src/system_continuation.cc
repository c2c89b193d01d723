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
#include "shooting.h"
#include "system_branch.h"
#include "system_period_map.h"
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
  v->RequireIntInRange("options.multiplicity", multiplicity, 1, 64);
  v->RequireIntInRange("options.max_iterations", max_iterations, 1, 1000);
  v->RequireInRange("options.tolerance", tolerance, 1e-15, 1e-2, true);
}

SystemSteadyResult FindSystemPeriodicOrbit(const SystemModel& system,
                                           const SystemShootingOptions& options,
                                           const CancellationToken* cancel) {
  internal::ValidateSystemRun(system, options);
  const auto started = std::chrono::steady_clock::now();
  internal::SystemPeriodMap map(system, options.solver);
  const int n = system.size();
  Eigen::VectorXd guess(2 * n);
  guess << internal::SystemEntries(options.guess_q, n), internal::SystemEntries(options.guess_v, n);
  const internal::ShootingResult<internal::SystemPeriodMap> shot = internal::Shoot(
      &map, guess, options.multiplicity, options.max_iterations, options.tolerance, cancel,
      internal::NewtonSteps::kWhole);
  SystemSteadyResult result;
  if (shot.outcome != RunOutcome::kCompleted || !shot.converged) {
    result.outcome = shot.outcome == RunOutcome::kCancelled      ? SteadyOutcome::kCancelled
                     : shot.outcome == RunOutcome::kSolverFailure ? SteadyOutcome::kSolverFailure
                                                                  : SteadyOutcome::kNotConverged;
    result.message = shot.message;
  } else {
    const RunOutcome described = internal::DescribeSystemPeriodicOrbit(
        &map, shot.state, shot.multiplicity, map.length_scale(), cancel, &result);
    if (described != RunOutcome::kCompleted) {
      result = SystemSteadyResult{};
      result.outcome = described == RunOutcome::kCancelled ? SteadyOutcome::kCancelled
                                                           : SteadyOutcome::kSolverFailure;
      result.message = described == RunOutcome::kCancelled ? "cancelled by the caller"
                                                           : map.propagator()->failure_message();
    }
    result.periods_to_converge = shot.iterations;
  }
  result.statistics = map.propagator()->statistics();
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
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
