// Bifurcation diagrams of coupled systems by brute force, as the gear pair's
// (gearrattle/bifurcation.h): one parameter (SystemParameter) stepped up and/or down
// through its values with the state carried from each value to the next, and at each
// value the attractor after a transient: its last strobe states, all 2N Lyapunov
// exponents and a verdict.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "gearrattle/bifurcation.h"
#include "gearrattle/cancellation.h"
#include "gearrattle/sweep_plan.h"
#include "gearrattle/system_continuation.h"
#include "gearrattle/system_lyapunov.h"

namespace gearrattle::core {

// Per value, by default: a diagram's (DefaultDiagramAttractor).
inline SystemLyapunovOptions DefaultSystemDiagramAttractor() {
  const LyapunovOptions pair = DefaultDiagramAttractor();
  SystemLyapunovOptions options;
  options.transient_periods = pair.transient_periods;
  options.periods = pair.periods;
  options.strobe_points = pair.strobe_points;
  return options;
}

struct SystemBifurcationSpec {
  SystemModel system;
  SystemParameter parameter;
  // The values, as a list or a range, in the axis's order (its `parameter` is not used:
  // `parameter` above says what varies). Counted without building it (axis.size()).
  SweepAxis axis;
  DiagramDirection direction = DiagramDirection::kUp;
  // Per value; its initial_q / initial_v are where the first value starts, its solver
  // is every value's.
  SystemLyapunovOptions attractor = DefaultSystemDiagramAttractor();
  // "axis.*" (CheckAxisValues) and the attractor options ("options.*",
  // "system.initial_state.*").
  void CheckInto(ViolationCollector* violations) const;
};

struct SystemDiagramPoint {
  std::size_t index = 0;        // in streaming order: the up pass first, then the down pass
  std::size_t value_index = 0;  // into the axis's values
  DiagramDirection direction = DiagramDirection::kUp;  // kUp or kDown
  double value = 0.0;
  bool valid = true;                       // false when the system is invalid at this value
  std::vector<FieldViolation> violations;  // why, when !valid (the pass carries on)
  SystemLyapunovResult attractor;
};

// One value of a diagram: the system with the value applied and the options with the
// state carried to it.
struct SystemDiagramValue {
  std::size_t index = 0;
  std::size_t value_index = 0;
  DiagramDirection direction = DiagramDirection::kUp;
  double value = 0.0;
  SystemModel system;
  SystemLyapunovOptions attractor;
};
// Solves one value; returns the state (q then q') the next value starts from (nullopt:
// the pass's start state, as after a value where the system is invalid or that failed).
using SystemDiagramSolver =
    std::function<std::optional<std::vector<double>>(const SystemDiagramValue&)>;

// The passes of `spec` (checked first: throws InvalidInputError), each value handed to
// `solve` in order while `proceed` says so.
void WalkSystemBifurcationDiagram(const SystemBifurcationSpec& spec, const SystemDiagramSolver& solve,
                                  const std::function<bool()>& proceed);

// Runs the passes on the calling thread, calling on_point after each value.
DiagramSummary TraceSystemBifurcationDiagram(
    const SystemBifurcationSpec& spec, const CancellationToken* cancel,
    const std::function<void(const SystemDiagramPoint&)>& on_point);

}  // namespace gearrattle::core
