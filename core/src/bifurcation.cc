#include "gearrattle/bifurcation.h"

#include <chrono>

#include "diagram_value.h"

namespace gearrattle::core {

std::string_view ToString(DiagramDirection direction) {
  switch (direction) {
    case DiagramDirection::kUp: return "up";
    case DiagramDirection::kDown: return "down";
    case DiagramDirection::kBoth: return "both";
  }
  return "unknown";
}

void BifurcationSpec::CheckInto(ViolationCollector* v) const {
  if (sweep.outer) v->Add("outer", "given", "none: a bifurcation diagram has one axis");
  if (GroupOf(sweep.inner.parameter) == ParameterGroup::kInitialState) {
    v->Add("axis.parameter", std::string(ToString(sweep.inner.parameter)),
           "a model input other than the initial state (the diagram carries the state "
           "from each value to the next)");
  }
  if (!v->empty()) return;
  try {
    SweepSpec line = sweep;
    line.continuation = ContinuationDirection::kForward;
    line.points.clear();
    const SweepPlan plan(std::move(line));
  } catch (const InvalidInputError& error) {
    // The plan names the sweep's inner axis; here it is the request's one axis.
    for (FieldViolation violation : error.violations()) {
      if (violation.field.starts_with("inner")) violation.field.replace(0, 5, "axis");
      v->Append({violation});
    }
  }
  attractor.CheckInto(v);
}

void WalkBifurcationDiagram(const BifurcationSpec& spec, const DiagramValueSolver& solve,
                            const std::function<bool()>& proceed) {
  ViolationCollector violations;
  spec.CheckInto(&violations);
  violations.ThrowIfAny();

  std::size_t index = 0;
  State carried = spec.sweep.steady.initial_state;
  // One pass is a sweep line under continuation: the plan orders it and carries the
  // state; `carried` takes the last state on to the next pass.
  auto pass = [&](DiagramDirection direction) {
    SweepSpec line = spec.sweep;
    line.continuation = direction == DiagramDirection::kUp ? ContinuationDirection::kForward
                                                            : ContinuationDirection::kBackward;
    line.points.clear();
    line.steady.initial_state = carried;
    const SweepPlan plan(std::move(line));
    plan.Walk(
        plan.work().front(),
        [&](const SweepPointInputs& point) {
          DiagramValueInputs value;
          value.index = index++;
          value.value_index = point.inner_index;
          value.direction = direction;
          value.value = point.inner_value;
          value.gear_pair = point.gear_pair;
          value.loading = point.loading;
          value.damping_law = point.damping_law;
          value.attractor = spec.attractor;
          value.attractor.solver = point.steady.solver;
          value.attractor.initial_state = point.steady.initial_state;
          const std::optional<State> next = solve(value);
          if (next) carried = *next;
          return next;
        },
        proceed);
  };
  if (spec.direction != DiagramDirection::kDown) pass(DiagramDirection::kUp);
  if (spec.direction != DiagramDirection::kUp && proceed()) pass(DiagramDirection::kDown);
}

DiagramSummary TraceBifurcationDiagram(const BifurcationSpec& spec,
                                       const CancellationToken* cancel,
                                       const DiagramCallback& on_point) {
  const auto started = std::chrono::steady_clock::now();
  DiagramSummary summary;
  auto solve = [&](const DiagramValueInputs& inputs) {
    return internal::DescribeDiagramValue<DiagramPoint>(
        inputs,
        [cancel](const DiagramValueInputs& v) {
          const Model model = ResolveModel(v.gear_pair, v.loading, v.damping_law).model;
          return ComputeLyapunov(model, v.attractor, cancel);
        },
        &summary, on_point);
  };
  WalkBifurcationDiagram(spec, solve, [&] { return !summary.cancelled && !IsCancelled(cancel); });
  summary.cancelled = summary.cancelled || IsCancelled(cancel);
  summary.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace gearrattle::core
