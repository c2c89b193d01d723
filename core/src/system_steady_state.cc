#include "gearrattle/system_steady_state.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <optional>
#include <cmath>
#include <string>

#include "period_detection.h"
#include "system_orbit_observer.h"
#include "system_propagator.h"
#include "system_strobe.h"
#include "strobe_accelerator.h"

namespace gearrattle::core {
namespace {

SteadyOutcome FromRun(RunOutcome outcome) {
  return outcome == RunOutcome::kCancelled ? SteadyOutcome::kCancelled : SteadyOutcome::kSolverFailure;
}

}  // namespace

void SystemSteadyOptions::CheckInto(ViolationCollector* v, int coordinates) const {
  internal::CheckSystemStart(v, solver, initial_q, initial_v, coordinates);
  v->RequireIntInRange("options.max_periods", max_periods, 2, 10000000);
  v->RequireIntInRange("options.max_multiplicity", max_multiplicity, 1, 64);
  v->RequireIntInRange("options.average_periods", average_periods, 0, 1000000);
  if (tolerance != 0.0) v->RequireInRange("options.x_tolerance_m", tolerance, 1e-300, 1e300, true);
}

double SystemLengthScale(const SystemModel& system) {
  double scale = 0.0;
  for (const ClearanceSpec& c : system.clearances) {
    if (c.upper) scale = std::max(scale, std::abs(*c.upper));
    if (c.lower) scale = std::max(scale, std::abs(*c.lower));
    if (c.upper && c.lower) scale = std::max(scale, *c.upper - *c.lower);
  }
  return scale > 0.0 && std::isfinite(scale) ? scale : 1.0;
}

SystemSteadyResult SolveSystemSteadyState(const SystemModel& system,
                                          const SystemSteadyOptions& options,
                                          const CancellationToken* cancel) {
  internal::ValidateSystemRun(system, options);

  const auto started = std::chrono::steady_clock::now();
  SystemSteadyResult result;
  auto finish = [&]() {
    result.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return result;
  };
  auto propagator = internal::MakeSystemPropagator(system, options.solver);
  const internal::SystemDynamics& dynamics = propagator->dynamics();
  const int n = system.size();
  const double period = system.Period();
  const double length = SystemLengthScale(system);
  const double tolerance = internal::SystemStrobeTolerance(system, options.solver, options.tolerance);
  const double rate = internal::FastestNaturalRate(dynamics);

  internal::SystemPhaseState phase;
  phase.q = internal::SystemEntries(options.initial_q, n);
  phase.v = internal::SystemEntries(options.initial_v, n);
  phase.region = dynamics.RegionOf(phase.q, phase.v);
  using Vector = Eigen::VectorXd;
  const internal::StrobeTest<Vector> test = internal::SystemStrobeTest(tolerance, rate, n);
  Vector initial(2 * n);
  initial << phase.q, phase.v;
  internal::StrobeAccelerator accelerator(test, tolerance, length, options.newton_acceleration);
  const internal::StrobeIteration<Vector> iterated = internal::IterateStrobes(
      initial, options.max_periods, options.max_multiplicity, test,
      [&](int p, Vector* y, bool* restart) {
        const Vector before = *y;
        if (!accelerator.WantsJump()) {
          const RunOutcome outcome = propagator->Advance(p, 0.0, period, &phase, nullptr, cancel);
          *y << phase.q, phase.v;
          accelerator.Observe(before, *y);
          return outcome;
        }
        // One period with its tangent map, then the Newton step on x = P(x) from it.
        internal::SystemTangentObserver tangent(2 * n);
        const RunOutcome outcome = propagator->Advance(p, 0.0, period, &phase, &tangent, cancel);
        *y << phase.q, phase.v;
        if (outcome != RunOutcome::kCompleted) return outcome;
        if (const std::optional<Vector> jumped = accelerator.Jump(before, *y, tangent.map())) {
          *y = *jumped;
          phase.q = y->head(n);
          phase.v = y->tail(n);
          phase.region = dynamics.RegionOf(phase.q, phase.v);
          *restart = true;
        }
        return outcome;
      });
  result.newton_steps = accelerator.jumps();
  result.statistics = propagator->statistics();
  if (iterated.outcome != RunOutcome::kCompleted) {
    result.outcome = FromRun(iterated.outcome);
    result.message = iterated.outcome == RunOutcome::kCancelled ? "cancelled by the caller"
                                                                : propagator->failure_message();
    return finish();
  }
  const int k = iterated.multiplicity > 0 ? iterated.multiplicity : 1;
  if (iterated.multiplicity > 0) {
    result.outcome = SteadyOutcome::kConverged;
    result.periods_to_converge = iterated.periods;
    result.multiplicity = iterated.multiplicity;
  } else {
    result.message = "no period-k repetition (k <= " + std::to_string(options.max_multiplicity) +
                     ") within " + std::to_string(options.max_periods) +
                     " periods: chaos, quasi-periodic motion, a drift or a long transient";
  }
  for (int j = k - 1; j >= 0; --j) {
    const Vector& y = iterated.history[iterated.history.size() - 1 - j];
    result.strobe_states.emplace_back(y.data(), y.data() + y.size());
  }

  // An orbit reached through Newton steps is checked for stability whether or not the
  // caller asked for the multipliers: Newton lands on unstable orbits as readily, and the
  // plain iteration (the definition of this result) only reaches attracting ones.
  const bool check_stability = result.converged() && result.newton_steps > 0;
  const bool average = !result.converged() && options.average_periods > 0;
  const RunOutcome described = internal::DescribeSystemOrbit(
      propagator.get(), length, average ? options.average_periods : k, &phase,
      (options.compute_floquet || check_stability) && result.converged(), cancel, &result,
      nullptr, options.rate_extrema);
  if (described == RunOutcome::kCompleted && average) result.averaged_periods = options.average_periods;
  if (described != RunOutcome::kCompleted) {
    result.outcome = FromRun(described);
    result.message = described == RunOutcome::kCancelled ? "cancelled by the caller"
                                                         : propagator->failure_message();
  } else if (check_stability && !result.floquet.stable) {
    SystemSteadyOptions plain = options;
    plain.newton_acceleration = false;
    SystemSteadyResult rerun = SolveSystemSteadyState(system, plain, cancel);
    rerun.newton_steps = -result.newton_steps;
    result = std::move(rerun);
    return finish();
  }
  if (!options.compute_floquet) result.floquet = SystemFloquet{};
  result.statistics = propagator->statistics();
  return finish();
}

}  // namespace gearrattle::core
