#include "stroboscopic_map.h"

#include "tangent.h"

namespace gearrattle::core::internal {

StroboscopicMap::StroboscopicMap(const Model& model, const SolverOptions& solver)
    : model_(model), b_(model.half_backlash_m), wn_(model.NaturalFrequency()),
      propagator_(MakePropagator(model, solver)) {}

std::optional<State> StroboscopicMap::NewtonStep(const ScaledMatrix2& jacobian,
                                                 const State& residual) const {
  const double scale = std::exp(jacobian.log_scale);
  const double a = jacobian.m.a11 * scale - 1.0, b = jacobian.m.a12 * scale;
  const double c = jacobian.m.a21 * scale, d = jacobian.m.a22 * scale - 1.0;
  const double det = a * d - b * c;
  if (!(std::abs(det) > 0.0) || !std::isfinite(det)) return std::nullopt;
  const State step{-(d * residual.x_m - b * residual.v_m_s) / det,
                   -(-c * residual.x_m + a * residual.v_m_s) / det};
  if (!std::isfinite(step.x_m) || !std::isfinite(step.v_m_s)) return std::nullopt;
  return step;
}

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
