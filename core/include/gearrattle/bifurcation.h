// Bifurcation diagrams by brute force: one parameter stepped up and/or down through a
// list of values, the state carried from each value to the next (so that coexisting
// attractors and hysteresis show), and at each value the attractor reached after a
// transient described by its strobe points, its Lyapunov exponents and a verdict.
// The values and their checks are a sweep's (SweepPlan): one inner axis, no outer one.
#pragma once

#include <functional>
#include <vector>

#include "gearrattle/cancellation.h"
#include "gearrattle/lyapunov.h"
#include "gearrattle/sweep_plan.h"

namespace gearrattle::core {

// kUp walks the values in the axis's order (from the range's start to its stop), kDown
// in reverse, kBoth up and then back down from where the up pass ended.
enum class DiagramDirection { kUp, kDown, kBoth };
std::string_view ToString(DiagramDirection direction);

// Per value, by default: fewer periods than a Lyapunov call's (a diagram has many
// values, and its exponents need only tell the sign) and strobe points to draw.
inline LyapunovOptions DefaultDiagramAttractor() {
  LyapunovOptions options;
  options.transient_periods = 500;
  options.periods = 500;
  options.strobe_points = 64;
  return options;
}

struct BifurcationSpec {
  // The base model and the axis (spec.inner); spec.steady.initial_state is where the
  // first value starts, spec.steady.solver the solver. The rest of spec.steady and
  // spec.continuation are not used: the direction decides the order.
  SweepSpec sweep;
  DiagramDirection direction = DiagramDirection::kUp;
  // Per value (its solver and initial state are replaced by the above): the transient
  // discarded, the periods averaged for the exponents, the strobe points kept.
  LyapunovOptions attractor = DefaultDiagramAttractor();

  // Records every violation: the axis's as the request's "axis.*" (the sweep plan's
  // "inner.*"), "outer" when one is given, and the attractor options' ("options.*").
  void CheckInto(ViolationCollector* violations) const;
};

struct DiagramPoint {
  std::size_t index = 0;  // in streaming order: the up pass first, then the down pass
  std::size_t value_index = 0;  // into the axis's values
  DiagramDirection direction = DiagramDirection::kUp;  // kUp or kDown
  double value = 0.0;
  bool valid = true;                       // false when the model rejected this value
  std::vector<FieldViolation> violations;  // why, when !valid (the pass carries on)
  LyapunovResult attractor;
};

struct DiagramSummary {
  std::size_t points = 0;
  bool cancelled = false;
  double wall_time_s = 0.0;
};

using DiagramCallback = std::function<void(const DiagramPoint&)>;

// The inputs of one value of a diagram, in streaming order.
struct DiagramValueInputs {
  std::size_t index = 0;
  std::size_t value_index = 0;
  DiagramDirection direction = DiagramDirection::kUp;
  double value = 0.0;
  GearPairSpec gear_pair;  // with the value applied
  LoadingSpec loading;
  DampingLaw damping_law = DampingLaw::kNonlinear;
  LyapunovOptions attractor;  // its initial_state: the state carried to this value
};
// Solves one value; returns the state the next value starts from (nullopt: the pass's
// start state, as after a value the model rejects or that failed).
using DiagramValueSolver = std::function<std::optional<State>(const DiagramValueInputs&)>;

// The passes of `spec` (checked first: throws InvalidInputError), each value handed to
// `solve` in order while `proceed` says so. TraceBifurcationDiagram solves with
// ComputeLyapunov; a service solves through its cache.
void WalkBifurcationDiagram(const BifurcationSpec& spec, const DiagramValueSolver& solve,
                            const std::function<bool()>& proceed);

// Runs the passes in order on the calling thread, calling on_point after each value.
// Throws InvalidInputError for a bad spec.
DiagramSummary TraceBifurcationDiagram(const BifurcationSpec& spec,
                                       const CancellationToken* cancel,
                                       const DiagramCallback& on_point);

}  // namespace gearrattle::core
