#include "system_period_map.h"

#include <cmath>

#include "system_orbit_observer.h"
#include "system_strobe.h"

namespace gearrattle::core::internal {

SystemPeriodMap::SystemPeriodMap(const SystemModel& system, const SolverOptions& solver)
    : propagator_(MakeSystemPropagator(system, solver)), length_(SystemLengthScale(system)) {}

const Eigen::VectorXd& SystemPeriodMap::scale() const {
  if (scale_.size() == 0) {
    const Eigen::Index n = propagator_->dynamics().size();
    scale_ = Eigen::VectorXd::Constant(2 * n, 1.0 / length_);
    scale_.tail(n) /= FastestNaturalRate(propagator_->dynamics());
  }
  return scale_;
}

RunOutcome SystemPeriodMap::Apply(const State& z, int k, bool with_jacobian, Image* image,
                                  const CancellationToken* cancel) {
  const SystemDynamics& dynamics = propagator_->dynamics();
  const Eigen::Index n = z.size() / 2;
  SystemPhaseState phase;
  phase.q = z.head(n);
  phase.v = z.tail(n);
  phase.region = dynamics.RegionOf(phase.q, phase.v);
  std::optional<SystemTangentObserver> tangent;
  if (with_jacobian) tangent.emplace(static_cast<int>(z.size()));
  for (int p = 0; p < k; ++p) {
    const RunOutcome outcome = propagator_->Advance(p, 0.0, dynamics.period(), &phase,
                                                    tangent ? &*tangent : nullptr, cancel);
    if (outcome != RunOutcome::kCompleted) {
      failure_ = outcome == RunOutcome::kCancelled ? "cancelled by the caller"
                                                   : propagator_->failure_message();
      return outcome;
    }
  }
  image->state.resize(z.size());
  image->state << phase.q, phase.v;
  if (tangent) image->jacobian = tangent->map().m * std::exp(tangent->map().log_scale);
  return RunOutcome::kCompleted;
}

std::optional<SystemPeriodMap::State> SystemPeriodMap::NewtonStep(const Jacobian& monodromy,
                                                                  const State& residual) const {
  const Eigen::Index d = residual.size();
  const Eigen::VectorXd& unit = scale();
  const Eigen::MatrixXd scaled = unit.asDiagonal() *
                                 (monodromy - Eigen::MatrixXd::Identity(d, d)) *
                                 unit.cwiseInverse().asDiagonal();
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(scaled);
  if (!lu.isInvertible()) return std::nullopt;
  const State step = -lu.solve(residual.cwiseProduct(unit)).cwiseQuotient(unit);
  if (!step.allFinite()) return std::nullopt;
  return step;
}

RunOutcome DescribeSystemPeriodicOrbit(SystemPeriodMap* map, const Eigen::VectorXd& z, int k,
                                       double length, const CancellationToken* cancel,
                                       SystemSteadyResult* orbit) {
  *orbit = SystemSteadyResult{};
  SystemPropagator* propagator = map->propagator();
  const Eigen::Index n = z.size() / 2;
  SystemPhaseState phase;
  phase.q = z.head(n);
  phase.v = z.tail(n);
  phase.region = propagator->dynamics().RegionOf(phase.q, phase.v);
  const RunOutcome outcome = DescribeSystemOrbit(propagator, length, k, &phase, true,
                                                 cancel, orbit, &orbit->strobe_states);
  if (outcome != RunOutcome::kCompleted) return outcome;
  orbit->outcome = SteadyOutcome::kConverged;
  orbit->multiplicity = k;
  orbit->duration_s = k * propagator->dynamics().period();
  return RunOutcome::kCompleted;
}

}  // namespace gearrattle::core::internal
