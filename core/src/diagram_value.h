// Internal: what the gear pair's and the systems' TraceBifurcationDiagram do with one value
// of a diagram: describe its attractor (or why its model is invalid), hand the point on,
// and say where the next value starts.
#pragma once

#include <functional>
#include <optional>

#include "gearrattle/bifurcation.h"
#include "gearrattle/input_error.h"

namespace gearrattle::core::internal {

// `compute(value)` gives the attractor (throwing InvalidInputError for a model the value
// spoils); the point goes to on_point unless the run was cancelled; the result is the
// attractor's final state, or nullopt (the pass's start) when there is none to carry.
template <typename Point, typename Value, typename Compute>
auto DescribeDiagramValue(const Value& value, const Compute& compute, DiagramSummary* summary,
                          const std::function<void(const Point&)>& on_point)
    -> std::optional<decltype(Point{}.attractor.final_state)> {
  Point point;
  point.index = value.index;
  point.value_index = value.value_index;
  point.direction = value.direction;
  point.value = value.value;
  try {
    point.attractor = compute(value);
  } catch (const InvalidInputError& error) {
    point.valid = false;
    point.violations = error.violations();
  }
  if (point.valid && point.attractor.outcome == RunOutcome::kCancelled) {
    summary->cancelled = true;
    return std::nullopt;
  }
  ++summary->points;
  if (on_point) on_point(point);
  if (!point.valid || point.attractor.outcome != RunOutcome::kCompleted) return std::nullopt;
  return point.attractor.final_state;
}

}  // namespace gearrattle::core::internal
