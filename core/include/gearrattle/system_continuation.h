// Numerical continuation of a branch of period-k orbits of a coupled system in one
// parameter, by pseudo-arclength, as the gear pair's (gearrattle/continuation.h): the
// fixed points of P^k(z; lambda) - z = 0 in (z, lambda), z the 2N strobe state, predicted
// along the tangent and corrected by Newton's method with the exact state Jacobian (the
// monodromy minus I) and the parameter derivative by central differences. Stable and
// unstable orbits alike; the events between two points are located by bisection along
// the step and reported on a point of their own:
//   fold             the tangent's parameter component changes sign (a multiplier at +1)
//   period doubling  det(M + I) = prod (1 + mu_i) changes sign (a real mu through -1)
//   Neimark-Sacker   the number of complex multipliers outside the unit circle changes
//   grazing          an element's contact entries per orbit change (a contact gained or
//                    lost: a non-smooth point, where the branch goes on)
#pragma once

#include <functional>
#include <string>

#include "gearrattle/cancellation.h"
#include "gearrattle/continuation.h"
#include "gearrattle/system.h"
#include "gearrattle/system_steady_state.h"

namespace gearrattle::core {

enum class SystemParameter {
  kFrequencyHz,     // forcing.frequency_hz
  kExcitationScale,  // a factor on every harmonic amplitude (1: the system as given)
};
std::string_view ToString(SystemParameter parameter);

struct SystemContinuationSpec {
  SystemModel system;
  // The start: the steady state at `start` from steady.initial_q / initial_v (its k is the
  // branch's); steady.solver for every evaluation.
  SystemSteadyOptions steady;
  SystemParameter parameter = SystemParameter::kFrequencyHz;
  double start = 0.0;
  double stop = 0.0;
  int max_points = 200;
  // Arclength steps in the scaled space (q over the length scale, q' over it times the
  // fastest natural rate, lambda over |stop - start|).
  double initial_step = 0.01;
  double max_step = 0.05;
  double min_step = 1e-7;
  // "continuation.*" and the steady options' names.
  void CheckInto(ViolationCollector* violations) const;
};

struct SystemBranchPoint {
  std::size_t index = 0;
  double value = 0.0;
  // The orbit at this point: strobe_states (k of them), multiplicity, metrics, floquet;
  // periods_to_converge holds the corrector's iterations.
  SystemSteadyResult orbit;
  BranchEvent event = BranchEvent::kNone;
};

using SystemBranchCallback = std::function<void(const SystemBranchPoint&)>;

// The system at a parameter value.
SystemModel SystemAt(const SystemModel& system, SystemParameter parameter, double value);

// A periodic orbit of a system by shooting: Newton's method on P^k(z) - z = 0 from a
// guess, with the exact monodromy (the continuation's corrector at a fixed parameter),
// stable or not.
struct SystemShootingOptions {
  SolverOptions solver;
  std::vector<double> guess_q, guess_v;  // the strobe state at t = 0 (empty: zero)
  int multiplicity = 1;                  // k, in forcing periods
  int max_iterations = 12;
  // Converged when |P^k(z) - z| is below this in units of the length scale (q) and of
  // it times the fastest natural rate (q'): 1e-10, a thousand times the exact map's
  // accuracy.
  double tolerance = 1e-10;
  // "system.initial_state.*" (the guess), "system.solver.*", "options.*".
  void CheckInto(ViolationCollector* violations, int coordinates) const;
};

// The orbit as a steady-state result: kConverged with periods_to_converge the Newton
// iterations, multiplicity k, its k strobe states ending with the one found, the metrics
// and the multipliers; kNotConverged when Newton did not converge (message says so).
SystemSteadyResult FindSystemPeriodicOrbit(const SystemModel& system,
                                           const SystemShootingOptions& options,
                                           const CancellationToken* cancel = nullptr);

// Throws InvalidInputError for a bad spec or system.
ContinuationSummary ContinueSystem(const SystemContinuationSpec& spec,
                                   const CancellationToken* cancel,
                                   const SystemBranchCallback& on_point);

}  // namespace gearrattle::core
