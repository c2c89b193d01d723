// Internal: a system's k-period strobe map z -> P^k(z) (z = (q, q') at t = 0) and its
// exact monodromy, with the kernels that shooting (shooting.h) needs; the system's
// counterpart of the gear pair's StroboscopicMap. Continuation's map (system_branch.h)
// and FindSystemPeriodicOrbit are written on it.
#pragma once

#include <Eigen/Dense>

#include <memory>
#include <optional>
#include <string>

#include "gearrattle/system_steady_state.h"
#include "system_propagator.h"

namespace gearrattle::core::internal {

class SystemPeriodMap {
 public:
  using State = Eigen::VectorXd;
  using Jacobian = Eigen::MatrixXd;
  // Residuals in units of the length scale L (q) and of L times the fastest natural rate (q').
  static constexpr const char* kUnit = "(scaled)";
  struct Image {
    Eigen::VectorXd state;
    Eigen::MatrixXd jacobian;  // unscaled; left as it was unless asked for
  };

  SystemPeriodMap(const SystemModel& system, const SolverOptions& solver);

  // k periods from z; the monodromy when `with_jacobian`. Anything but kCompleted leaves
  // *image undefined and failure() says why.
  RunOutcome Apply(const State& z, int k, bool with_jacobian, Image* image,
                   const CancellationToken* cancel);

  // -(M - I)^-1 residual, solved in the scaled space; nothing when M - I is singular.
  std::optional<State> NewtonStep(const Jacobian& monodromy, const State& residual) const;
  double Norm(const State& d) const { return d.cwiseProduct(scale()).lpNorm<Eigen::Infinity>(); }
  static State Difference(const State& a, const State& b) { return a - b; }
  static State Moved(const State& z, double lambda, const State& step) { return z + lambda * step; }

  const std::string& failure() const { return failure_; }
  SystemPropagator* propagator() { return propagator_.get(); }
  double length_scale() const { return length_; }
  // 1 / L, then 1 / (L r); worked out when first asked (continuation's maps never ask).
  const Eigen::VectorXd& scale() const;

 private:
  std::unique_ptr<SystemPropagator> propagator_;
  double length_;
  mutable Eigen::VectorXd scale_;
  std::string failure_;
};

// The periodic orbit through z with k periods, described on `map` with `length` the scale
// of its metrics: its metrics and multipliers, its k strobe states (the last one z's
// image), kConverged, multiplicity k and the duration; on anything but kCompleted the
// result is partial.
RunOutcome DescribeSystemPeriodicOrbit(SystemPeriodMap* map, const Eigen::VectorXd& z, int k,
                                       double length, const CancellationToken* cancel,
                                       SystemSteadyResult* orbit);

}  // namespace gearrattle::core::internal
