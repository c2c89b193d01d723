#include "gearrattle/system_bifurcation.h"

#include <chrono>
#include <cmath>
#include <string>

#include "diagram_value.h"
#include "gearrattle/sweep_plan.h"

namespace gearrattle::core {

void SystemBifurcationSpec::CheckInto(ViolationCollector* v) const {
  if (parameter.IsInitialState()) {
    v->Add("axis.system_parameter", ToString(parameter),
           "a parameter of the system (a diagram carries each value's state to the next; "
           "an initial state is a sweep's)");
  }
  CheckAxisValues(axis, "axis", v);
  attractor.CheckInto(v, system.size());
}

void WalkSystemBifurcationDiagram(const SystemBifurcationSpec& spec, const SystemDiagramSolver& solve,
                                  const std::function<bool()>& proceed) {
  ValidateSystem(spec.system);
  ViolationCollector violations;
  spec.CheckInto(&violations);
  violations.ThrowIfAny();

  const std::size_t n = static_cast<std::size_t>(spec.system.size());
  std::vector<double> carried(spec.attractor.initial_q);
  carried.resize(n, 0.0);
  std::vector<double> carried_v(spec.attractor.initial_v);
  carried_v.resize(n, 0.0);
  carried.insert(carried.end(), carried_v.begin(), carried_v.end());
  const std::vector<double> values = AxisValues(spec.axis);
  std::size_t index = 0;
  // A pass starts from the state the previous one ended with; a value that gives no
  // state sends the next back to the pass's start (WalkLine, as a sweep's line).
  auto pass = [&](DiagramDirection direction) {
    const std::vector<double> start = carried;
    WalkLine(
        0, values.size(),
        direction == DiagramDirection::kUp ? ContinuationDirection::kForward
                                           : ContinuationDirection::kBackward,
        start, start,
        [&](std::size_t i, const std::vector<double>& state) {
          SystemDiagramValue value;
          value.index = index++;
          value.value_index = i;
          value.direction = direction;
          value.value = values[i];
          value.system = SystemAt(spec.system, spec.parameter, value.value);
          value.attractor = spec.attractor;
          value.attractor.initial_q.assign(state.begin(),
                                           state.begin() + static_cast<std::ptrdiff_t>(n));
          value.attractor.initial_v.assign(state.begin() + static_cast<std::ptrdiff_t>(n),
                                           state.end());
          std::optional<std::vector<double>> next = solve(value);
          if (next) carried = *next;
          return next;
        },
        proceed);
  };
  if (spec.direction != DiagramDirection::kDown) pass(DiagramDirection::kUp);
  if (spec.direction != DiagramDirection::kUp && proceed()) pass(DiagramDirection::kDown);
}

DiagramSummary TraceSystemBifurcationDiagram(
    const SystemBifurcationSpec& spec, const CancellationToken* cancel,
    const std::function<void(const SystemDiagramPoint&)>& on_point) {
  const auto started = std::chrono::steady_clock::now();
  DiagramSummary summary;
  auto solve = [&](const SystemDiagramValue& value) {
    return internal::DescribeDiagramValue<SystemDiagramPoint>(
        value,
        [cancel](const SystemDiagramValue& v) {
          return ComputeSystemLyapunov(v.system, v.attractor, cancel);
        },
        &summary, on_point);
  };
  WalkSystemBifurcationDiagram(spec, solve, [&] { return !summary.cancelled && !IsCancelled(cancel); });
  summary.cancelled = summary.cancelled || IsCancelled(cancel);
  summary.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace gearrattle::core
