#include "orbit_pass.h"

#include <utility>

#include "orbit_observer.h"
#include "tangent.h"

namespace gearrattle::core::internal {

RunOutcome WalkOrbit(const Model& model, Propagator* propagator, int k, const OrbitWalk& walk,
                     PhaseState* phase_state, SteadyStateResult* result,
                     const CancellationToken* cancel, std::vector<State>* cycle) {
  const double period = model.Period();
  OrbitObserver orbit(model, k * period, k * walk.samples_per_period,
                      {.keep_samples = walk.keep_samples, .with_tangent = true,
                       .with_envelopes = walk.with_envelopes});
  for (int p = 0; p < k; ++p) {
    const RunOutcome outcome = propagator->Advance(p, 0.0, period, phase_state, &orbit, cancel);
    if (outcome != RunOutcome::kCompleted) {
      result->message = outcome == RunOutcome::kCancelled ? "cancelled by the caller"
                                                          : propagator->failure_message();
      return outcome;
    }
    if (cycle != nullptr) cycle->push_back(phase_state->state);
  }
  // Closing sample at k T (arcs are half-open); tau = T is phase 0 again.
  orbit.AddClosingSample(SampleFromState(model, k * period, 0.0, *phase_state));
  result->metrics = orbit.Finish();
  result->orbit = std::move(orbit.samples());
  result->orbit_events = std::move(orbit.events());
  if (walk.with_floquet) {
    result->floquet = AnalyzeMonodromy(
        orbit.monodromy(),
        result->metrics.grazing_margin_m < kGrazingTolerance * model.half_backlash_m);
  }
  return RunOutcome::kCompleted;
}

}  // namespace gearrattle::core::internal
