// Periodic orbits by shooting: Newton's method on G(z) = P^k(z) - z, P the stroboscopic
// map, with the exact Jacobian M - I (M the monodromy of the k periods). Unlike the
// stroboscopic iteration, it converges to unstable orbits as well, from a guess close
// enough to them.
#pragma once

#include <string>

#include "gearrattle/cancellation.h"
#include "gearrattle/model.h"
#include "gearrattle/steady_state.h"

namespace gearrattle::core {

struct ShootingOptions {
  SolverOptions solver;
  State guess;           // the state at t = 0 (a strobe point) to start Newton from
  int multiplicity = 1;  // k: the period looked for, in forcing periods
  int max_iterations = 40;
  // Converged when the residual |P^k(z) - z| is below this in units of b (x) and b w_n
  // (v): 1e-12 b is far below any physical distance and a few hundred times the
  // rounding of one map evaluation.
  double tolerance = 1e-12;
  int samples_per_period = 2048;  // of the orbit returned
  bool keep_orbit_samples = true;
  bool compute_envelopes = false;  // as SteadyStateOptions::compute_envelopes

  // Records every violation (field names "model.initial_state.*", "model.solver.*", "options.*"
  // for multiplicity, max_iterations, tolerance and samples_per_period).
  void CheckInto(ViolationCollector* violations) const;
};

// The orbit as a steady-state result: outcome kConverged when Newton converged
// (periods_to_converge is then the number of Newton iterations), multiplicity the
// smallest period that divides k at which the orbit repeats, its k strobe points ending
// with the one found, the metrics and the Floquet analysis, stable or not; kNotConverged
// when Newton did not converge (message says why). Throws InvalidInputError for bad input.
SteadyStateResult FindPeriodicOrbit(const Model& model, const ShootingOptions& options,
                                    const CancellationToken* cancel = nullptr);

}  // namespace gearrattle::core
