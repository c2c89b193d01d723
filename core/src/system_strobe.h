// Internal: what the system's steady state, Lyapunov exponents and continuation share:
// the strobe comparison in the system's own units (positions in its length unit,
// velocities over its fastest natural rate), the default tolerances and the start state.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "gearrattle/input_error.h"
#include "gearrattle/solver_options.h"
#include "gearrattle/system.h"
#include "period_detection.h"
#include "system_dynamics.h"

namespace gearrattle::core::internal {

// Default strobe tolerances, relative to the length scale: the exact map converges to its
// last bits (a few hundred ulps of the clearances), CVODE's per-period error sits far
// above that (as the gear pair's 1e-17 m and 1e-13 m are of b = 50 um).
inline constexpr double kSystemExactRelativeTolerance = 1e-13;
inline constexpr double kSystemCvodeRelativeTolerance = 1e-9;

// `tolerance` when given (non-zero), else the solver's default times the length scale.
double SystemStrobeTolerance(const SystemModel& system, const SolverOptions& solver,
                             double tolerance);

// The fastest natural rate with every element in contact, sqrt(max eig M^-1 K_all); the
// forcing's rate when nothing is stiff.
double FastestNaturalRate(const SystemDynamics& dynamics);

// Strobe states (q then q', 2N) repeat when every |dq| < tolerance and every
// |dq'| < tolerance * rate; distances in units of q.
StrobeTest<Eigen::VectorXd> SystemStrobeTest(double tolerance, double rate, int n);

// Records the violations of a run's solver and start (the initial q and q', N entries
// each or none), named as the API's system message holds them: "system.solver.kind",
// "system.initial_state.q[1]" (the solver's own names, "model.solver.*", are moved).
void CheckSystemStart(ViolationCollector* violations, const SolverOptions& solver,
                      const std::vector<double>& initial_q, const std::vector<double>& initial_v,
                      int coordinates);

// Throws InvalidInputError naming every bad field of a run's system and options (any
// options type with CheckInto(ViolationCollector*, int coordinates)).
template <typename Options>
void ValidateSystemRun(const SystemModel& system, const Options& options) {
  ValidateSystem(system);
  ViolationCollector violations;
  options.CheckInto(&violations, system.size());
  violations.ThrowIfAny();
}

// The N entries given, zeros when none are (validation has checked the length).
Eigen::VectorXd SystemEntries(const std::vector<double>& x, int n);

}  // namespace gearrattle::core::internal
