// Internal: the interface both system engines implement, as the gear pair's Propagator
// (propagator.h) is for its engines: advance the motion through one stretch of one forcing
// period (tau in [0, T]) and report what happened to an observer.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>

#include "gearrattle/cancellation.h"
#include "gearrattle/simulate.h"
#include "gearrattle/solver_options.h"
#include "system_dynamics.h"

namespace gearrattle::core::internal {

// The state (q then q') and the region it is in (on a stop the region depends on the
// direction of travel, so it cannot be recovered from q alone).
struct SystemPhaseState {
  Eigen::VectorXd q, v;
  RegionKey region = 0;
};

class SystemObserver {
 public:
  virtual ~SystemObserver() = default;
  // Absolute time of the next sample wanted (+inf: none); after OnSample, the next.
  virtual double NextSampleTime() const { return std::numeric_limits<double>::infinity(); }
  virtual void OnSample(double /*t*/, RegionKey /*region*/, const Eigen::VectorXd& /*q*/,
                        const Eigen::VectorXd& /*v*/, const Eigen::VectorXd& /*acceleration*/) {}
  // Every arc [t_begin, t_end] spent in one region, in order, and q and q' at its end
  // (extrema of the coordinates may sit exactly on an arc's end, and those of their rates
  // there too, where q'' jumps).
  virtual void OnArc(RegionKey /*region*/, double /*t_begin*/, double /*t_end*/,
                     const Eigen::VectorXd& /*q_end*/, const Eigen::VectorXd& /*v_end*/) {}
  // An element leaves `before` for `after` at t; gap_rate is w_e . q' there.
  virtual void OnSwitch(double /*t*/, int /*element*/, ElementState /*before*/,
                        ElementState /*after*/, double /*gap_rate*/) {}
  // Turning points inside the arcs, only when wanted: of every coordinate q_i (index i <
  // N) and of every element's gap w_e . q (index N + e).
  virtual bool WantsTurningPoints() const { return false; }
  virtual void OnTurningPoint(double /*t*/, int /*index*/, double /*value*/,
                              bool /*is_maximum*/) {}
  // With the turning points, only when wanted too: those of every coordinate's rate q_i'
  // (zeros of q_i'' inside the arcs), and q_i' there.
  virtual bool WantsRateTurningPoints() const { return false; }
  virtual void OnRateTurningPoint(double /*t*/, int /*coordinate*/, double /*rate*/) {}
  // The tangent dynamics: after each OnArc its state-transition matrix (2N x 2N), then at
  // a switch the saltation matrix.
  virtual bool WantsTangent() const { return false; }
  virtual void OnTransition(const Eigen::MatrixXd& /*transition*/) {}
  virtual void OnSaltation(const Eigen::MatrixXd& /*saltation*/) {}
  // Gauss-Legendre nodes on every arc (propagator.h's rule, pieces of 2 rad of the
  // region's fastest rate): integrals over the motion to round-off.
  virtual bool WantsQuadrature() const { return false; }
  virtual void OnQuadratureNode(RegionKey /*region*/, double /*tau*/, double /*weight*/,
                                const Eigen::VectorXd& /*q*/, const Eigen::VectorXd& /*v*/) {}
};

class SystemPropagator {
 public:
  virtual ~SystemPropagator() = default;
  // From tau_begin to tau_end (0 <= tau_begin < tau_end <= T) of period `period_index`.
  virtual RunOutcome Advance(std::int64_t period_index, double tau_begin, double tau_end,
                             SystemPhaseState* state, SystemObserver* observer,
                             const CancellationToken* cancel) = 0;
  virtual const SolverStatistics& statistics() const = 0;
  virtual std::string failure_message() const = 0;
  virtual const SystemDynamics& dynamics() const = 0;
};

std::unique_ptr<SystemPropagator> MakeSystemExactPropagator(const SystemModel& model);
std::unique_ptr<SystemPropagator> MakeSystemCvodePropagator(const SystemModel& model,
                                                            const CvodeOptions& options);
std::unique_ptr<SystemPropagator> MakeSystemPropagator(const SystemModel& model,
                                                       const SolverOptions& solver);

// The saltation matrix of element e switching from `before` to `after`: [[I, 0],
// [-+ c_e M^-1 w_e w_e^T, I]] (entering contact: minus), the same for any crossing rate.
Eigen::MatrixXd SystemSaltation(const SystemDynamics& dynamics, int element,
                                ElementState before, ElementState after);

}  // namespace gearrattle::core::internal
