#include "stroboscopic_map.h"

#include "tangent.h"

namespace gearrattle::core::internal {

StroboscopicMap::StroboscopicMap(const Model& model, const SolverOptions& solver)
    : model_(model), propagator_(MakePropagator(model, solver)) {}

RunOutcome StroboscopicMap::Apply(const State& z, int k, bool with_jacobian, Image* image,
                                  const CancellationToken* cancel) {
  PhaseState phase_state{z, InitialRegion(model_, z, model_.phase_rad)};
  TangentAccumulator tangent;
  PropagationObserver* observer = with_jacobian ? &tangent : nullptr;
  const double period = model_.Period();
  for (int n = 0; n < k; ++n) {
    const RunOutcome outcome = propagator_->Advance(n, 0.0, period, &phase_state, observer, cancel);
    if (outcome != RunOutcome::kCompleted) {
      failure_ = outcome == RunOutcome::kCancelled ? "cancelled by the caller"
                                                   : propagator_->failure_message();
      return outcome;
    }
  }
  image->state = phase_state.state;
  image->region = phase_state.region;
  image->jacobian = tangent.monodromy();
  return RunOutcome::kCompleted;
}

}  // namespace gearrattle::core::internal
