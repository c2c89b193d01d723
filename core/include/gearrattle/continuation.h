// Numerical continuation of a branch of period-k orbits in one model parameter, by
// pseudo-arclength: the fixed points of P^k(z; lambda) - z = 0 in (z, lambda), predicted
// along the branch's tangent and corrected by Newton's method with the exact state
// Jacobian (the monodromy minus I) and the parameter derivative by central differences.
// Unstable orbits are followed as well as stable ones, round folds and through period
// doublings; the points where the branch does something are located and reported:
//   fold             a real multiplier through +1 (the branch turns back in lambda)
//   period doubling  a real multiplier through -1 (a period-2k branch starts there)
//   Neimark-Sacker   a complex pair through |mu| = 1 (it cannot happen while the mesh
//                    is damped: det M = e^(-(c/m) tau_contact) < 1; the test is kept for
//                    models where it can)
//   grazing          the orbit's sequence of arcs changes (a contact gained or lost):
//                    a non-smooth point, where the branch goes on
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "gearrattle/cancellation.h"
#include "gearrattle/gear_pair.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/sweep_parameter.h"

namespace gearrattle::core {

struct ContinuationSpec {
  GearPairSpec gear_pair;
  LoadingSpec loading;
  DampingLaw damping_law = DampingLaw::kNonlinear;
  // The start: the steady state at `start` from steady.initial_state (its k is the
  // branch's), with steady.solver for every evaluation and steady.samples_per_period for
  // the orbits reported.
  SteadyStateOptions steady;
  SweepParameter parameter = SweepParameter::kFrequencyHz;  // a continuous model input
  double start = 0.0;
  double stop = 0.0;
  int max_points = 200;  // branch points reported, events included
  // Arclength steps in the scaled space of the branch (x / b, v / (b w_n), lambda over
  // |stop - start|): the first, the largest and the smallest before giving up.
  double initial_step = 0.01;
  double max_step = 0.05;
  double min_step = 1e-7;

  // Records every violation ("continuation.parameter", ".start", ".stop", ".max_points",
  // ".initial_step", ".max_step", ".min_step" and the steady options').
  void CheckInto(ViolationCollector* violations) const;
};

enum class BranchEvent { kNone, kFold, kPeriodDoubling, kNeimarkSacker, kGrazing };
std::string_view ToString(BranchEvent event);

struct BranchPoint {
  std::size_t index = 0;  // along the branch, events included
  double value = 0.0;     // the parameter
  // The orbit: poincare_points (its k strobe points, the last the branch's state),
  // multiplicity, metrics and floquet (stable or not). periods_to_converge is the number
  // of corrector iterations that found it.
  SteadyStateResult orbit;
  BranchEvent event = BranchEvent::kNone;  // located at this very point
  // At a period doubling: a period-2k orbit found next to it, where the new branch starts.
  std::optional<State> doubled_branch_start;
  double doubled_branch_value = 0.0;
};

enum class BranchEnd {
  kLeftInterval,    // the parameter reached start or stop
  kMaxPoints,
  kStepTooSmall,    // the corrector failed at the smallest step (message says where)
  kNoStartingOrbit, // the steady state at `start` did not converge
  kCancelled,
  kSolverFailure,
};
std::string_view ToString(BranchEnd end);

struct ContinuationSummary {
  BranchEnd end = BranchEnd::kLeftInterval;
  std::string message;
  std::size_t points = 0;
  int multiplicity = 0;  // k of the branch at its end (halved where it merged at a doubling)
  double wall_time_s = 0.0;
};

// Called once per branch point, in branch order, from the calling thread.
using BranchCallback = std::function<void(const BranchPoint&)>;

// Throws InvalidInputError for a bad spec or a base model that does not resolve (the
// model is resolved again at every parameter value; a value where it does not resolve
// ends the branch like the interval's end).
ContinuationSummary Continue(const ContinuationSpec& spec, const CancellationToken* cancel,
                             const BranchCallback& on_point);

}  // namespace gearrattle::core
