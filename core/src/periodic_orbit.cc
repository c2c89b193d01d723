#include "gearrattle/periodic_orbit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "orbit_pass.h"
#include "shooting.h"
#include "stroboscopic_map.h"
#include "validate_run.h"

namespace gearrattle::core {

void ShootingOptions::CheckInto(ViolationCollector* v) const {
  solver.CheckInto(v);
  v->RequireFinite("model.initial_state.x_m", guess.x_m);
  v->RequireFinite("model.initial_state.v_m_s", guess.v_m_s);
  v->RequireIntInRange("options.multiplicity", multiplicity, 1, 64);
  v->RequireIntInRange("options.max_iterations", max_iterations, 1, 1000);
  v->RequireInRange("options.tolerance", tolerance, 1e-16, 1e-3, true);
  v->RequireIntInRange("options.samples_per_period", samples_per_period, 1, 10000000);
}

SteadyStateResult FindPeriodicOrbit(const Model& model, const ShootingOptions& options,
                                    const CancellationToken* cancel) {
  internal::ValidateRun(model, options);

  const auto started = std::chrono::steady_clock::now();
  SteadyStateResult result;
  internal::StroboscopicMap map(model, options.solver);
  const internal::ShootingResult<internal::StroboscopicMap> shot = internal::Shoot(
      &map, options.guess, options.multiplicity, options.max_iterations, options.tolerance, cancel);
  result.statistics = map.propagator()->statistics();
  result.message = shot.message;
  if (shot.outcome != RunOutcome::kCompleted || !shot.converged) {
    result.outcome = shot.outcome == RunOutcome::kCancelled     ? SteadyOutcome::kCancelled
                     : shot.outcome == RunOutcome::kSolverFailure ? SteadyOutcome::kSolverFailure
                                                                  : SteadyOutcome::kNotConverged;
  } else {
    result.outcome = SteadyOutcome::kConverged;
    result.periods_to_converge = shot.iterations;
    result.multiplicity = shot.multiplicity;
    result.poincare_points = shot.cycle;
    internal::PhaseState phase_state{shot.state,
                                     internal::InitialRegion(model, shot.state, model.phase_rad)};
    const RunOutcome walked = internal::WalkOrbit(
        model, map.propagator(), shot.multiplicity,
        {.samples_per_period = options.samples_per_period,
         .keep_samples = options.keep_orbit_samples, .with_floquet = true,
         .with_envelopes = options.compute_envelopes},
        &phase_state, &result, cancel);
    if (walked != RunOutcome::kCompleted) {
      result.outcome = walked == RunOutcome::kCancelled ? SteadyOutcome::kCancelled
                                                        : SteadyOutcome::kSolverFailure;
    }
    result.statistics = map.propagator()->statistics();
  }
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace gearrattle::core
