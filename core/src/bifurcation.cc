#include "gearrattle/bifurcation.h"

#include <chrono>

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
    v->Add("inner.parameter", std::string(ToString(sweep.inner.parameter)),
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
    v->Append(error.violations());
  }
  attractor.CheckInto(v);
}

namespace {

class DiagramTracer {
 public:
  DiagramTracer(const BifurcationSpec& spec, const CancellationToken* cancel,
                const DiagramCallback& on_point)
      : spec_(spec), cancel_(cancel), on_point_(on_point) {}

  // One pass over the values in `direction`, from `*start`; leaves in *start the state
  // the last value reached.
  void Pass(DiagramDirection direction, State* start) {
    SweepSpec line = spec_.sweep;
    line.continuation = direction == DiagramDirection::kUp ? ContinuationDirection::kForward
                                                            : ContinuationDirection::kBackward;
    line.points.clear();
    line.steady.initial_state = *start;
    const SweepPlan plan(std::move(line));
    plan.Walk(
        plan.work().front(),
        [&](const SweepPointInputs& inputs) { return Solve(inputs, direction, start); },
        [&] { return !cancelled_ && !IsCancelled(cancel_); });
  }

  bool cancelled() const { return cancelled_ || IsCancelled(cancel_); }
  std::size_t points() const { return next_index_; }

 private:
  std::optional<State> Solve(const SweepPointInputs& inputs, DiagramDirection direction,
                             State* last) {
    DiagramPoint point;
    point.index = next_index_;
    point.value_index = inputs.inner_index;
    point.direction = direction;
    point.value = inputs.inner_value;
    try {
      const Model model = ResolveModel(inputs.gear_pair, inputs.loading, inputs.damping_law).model;
      LyapunovOptions options = spec_.attractor;
      options.solver = inputs.steady.solver;
      options.initial_state = inputs.steady.initial_state;
      point.attractor = ComputeLyapunov(model, options, cancel_);
    } catch (const InvalidInputError& error) {
      point.valid = false;
      point.violations = error.violations();
    }
    if (point.valid && point.attractor.outcome == RunOutcome::kCancelled) {
      cancelled_ = true;
      return std::nullopt;
    }
    ++next_index_;
    if (on_point_) on_point_(point);
    if (!point.valid || point.attractor.outcome != RunOutcome::kCompleted) return std::nullopt;
    *last = point.attractor.final_state;
    return point.attractor.final_state;
  }

  const BifurcationSpec& spec_;
  const CancellationToken* cancel_;
  const DiagramCallback& on_point_;
  std::size_t next_index_ = 0;
  bool cancelled_ = false;
};

}  // namespace

DiagramSummary TraceBifurcationDiagram(const BifurcationSpec& spec,
                                       const CancellationToken* cancel,
                                       const DiagramCallback& on_point) {
  ViolationCollector violations;
  spec.CheckInto(&violations);
  violations.ThrowIfAny();
  const auto started = std::chrono::steady_clock::now();

  DiagramTracer tracer(spec, cancel, on_point);
  State state = spec.sweep.steady.initial_state;
  if (spec.direction != DiagramDirection::kDown) tracer.Pass(DiagramDirection::kUp, &state);
  if (spec.direction != DiagramDirection::kUp && !tracer.cancelled()) {
    tracer.Pass(DiagramDirection::kDown, &state);
  }
  DiagramSummary summary;
  summary.points = tracer.points();
  summary.cancelled = tracer.cancelled();
  summary.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace gearrattle::core
