// The plan of a parameter sweep: its axes checked and laid out as a grid, the points a
// caller selected, the units of work, the order in which continuation walks them and
// the inputs of every point. core's RunSweep (sweep.h) and the service's Sweep call run
// the same plan; they differ only in how a point is solved (the service goes through
// its cache) and in who runs the work (threads here, the service's worker pool there).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gearrattle/input_error.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/sweep_parameter.h"

namespace gearrattle::core {

// Evenly spaced values from start to stop, both included: value i is
// start + (stop - start) i / (steps - 1) and the last is stop itself (interpolating from
// both ends: start + i h would lose the end point to rounding); steps == 1 gives start.
struct LinearGrid {
  double start = 0.0;
  double stop = 0.0;
  std::uint64_t steps = 0;
};

struct SweepAxis {
  SweepParameter parameter = SweepParameter::kLoadRatio;
  // The values, listed, or else evenly spaced over `range` (exactly one of the two).
  std::vector<double> values;
  std::optional<LinearGrid> range;

  static SweepAxis List(SweepParameter parameter, std::vector<double> values);
  static SweepAxis Linear(SweepParameter parameter, double start, double stop,
                          std::uint64_t steps);
  // The number of values, without building them.
  std::uint64_t size() const;
};

// The rules of an axis's values, whatever its parameter: a list or a range (not both),
// at least one value, finite values and bounds, steps >= 1; named under `path`.
void CheckAxisValues(const SweepAxis& axis, const std::string& path, ViolationCollector* v);

// The axis's values in order: the list, or the range's grid (value i = start + (stop -
// start) i / (steps - 1), the last one stop itself).
std::vector<double> AxisValues(const SweepAxis& axis);

enum class ContinuationDirection { kNone, kForward, kBackward };

// One line of a sweep, or one pass of a bifurcation diagram, walked in continuation order
// (the same walk for the gear pair and for systems): points begin .. end - 1 (backward:
// from end - 1 down), each solved from `start` by solve(i, start) -> std::optional<State>.
// Under continuation the next point starts from the state a point returns, or from
// `line_start` after one that returns none; without it every point starts from `start`.
// When proceed() stops the walk before point i, returns i and the state it would start
// from; nullopt when the line was walked to its end.
template <class State, class Solve, class Proceed>
std::optional<std::pair<std::size_t, State>> WalkLine(std::size_t begin, std::size_t end,
                                                      ContinuationDirection direction,
                                                      State start, const State& line_start,
                                                      const Solve& solve, const Proceed& proceed) {
  const bool backward = direction == ContinuationDirection::kBackward;
  const std::size_t count = end - begin;
  for (std::size_t step = 0; step < count; ++step) {
    const std::size_t i = backward ? end - 1 - step : begin + step;
    if (!proceed()) return std::pair<std::size_t, State>{i, std::move(start)};
    std::optional<State> next = solve(i, start);
    if (direction != ContinuationDirection::kNone) start = next ? std::move(*next) : line_start;
  }
  return std::nullopt;
}

// Points [begin, end) of the grid, in index order.
struct IndexRange {
  std::uint64_t begin = 0;
  std::uint64_t end = 0;
};

// The rules of a selection of grid points, named "points[i]": ascending, not
// overlapping, inside the grid, and whole inner lines under continuation.
void CheckPointRanges(const std::vector<IndexRange>& points, std::uint64_t grid,
                      std::uint64_t inner_count, ContinuationDirection continuation,
                      ViolationCollector* violations);

struct SweepSpec {
  GearPairSpec gear_pair;
  LoadingSpec loading;
  DampingLaw damping_law = DampingLaw::kNonlinear;
  SweepAxis inner;                 // varies fastest
  std::optional<SweepAxis> outer;  // second dimension for 2-D grids
  SteadyStateOptions steady;       // its initial_state is the base point's

  // kForward/kBackward: each point of the inner axis starts from the steady state of
  // its neighbour (previous/next index), so that hysteresis shows. Points along one
  // inner line then run in order; lines of a 2-D grid run in parallel.
  ContinuationDirection continuation = ContinuationDirection::kNone;
  // Only these points (ascending, not overlapping; whole inner lines under
  // continuation); empty: all. Points keep their indices in the whole grid.
  std::vector<IndexRange> points;
  int threads = 1;  // RunSweep only
};

// Grid points of `spec` (inner size times outer size, saturating at UINT64_MAX), counted
// without building any axis: a service checks it against its limit first.
std::uint64_t CountGridPoints(const SweepSpec& spec);

// Where a point lies in its grid, for every engine's plan.
struct SweepPointPlace {
  std::uint64_t index = 0;  // outer_index * inner_count + inner_index
  std::size_t inner_index = 0;
  std::size_t outer_index = 0;
  double inner_value = 0.0;
  double outer_value = 0.0;  // 0 for a 1-D sweep
};

// The inputs of one point.
struct SweepPointInputs : SweepPointPlace {
  GearPairSpec gear_pair;
  LoadingSpec loading;
  DampingLaw damping_law = DampingLaw::kNonlinear;
  SteadyStateOptions steady;  // initial_state: where this point starts
};

// Consecutive points of one inner line, walked in continuation order (a single point
// without continuation). `start` is the state the first point walked starts from (a
// gear pair's State, a system's 2N strobe state).
template <class Start>
struct BasicSweepWorkItem {
  std::size_t outer_index = 0;
  std::size_t inner_begin = 0;
  std::size_t inner_end = 0;  // exclusive
  Start start;
};
using SweepWorkItem = BasicSweepWorkItem<State>;

// The work of a selection of grid points, for every engine's plan: one item per point
// without continuation, one per inner line under it (the selection holds whole lines
// then), each starting from line_start(outer_index).
template <class Start, class LineStart>
std::vector<BasicSweepWorkItem<Start>> LayOutSweepWork(const std::vector<IndexRange>& selected,
                                                       std::size_t inner_count,
                                                       ContinuationDirection continuation,
                                                       const LineStart& line_start) {
  std::vector<BasicSweepWorkItem<Start>> work;
  for (const IndexRange& r : selected) {
    if (continuation == ContinuationDirection::kNone) {
      for (std::uint64_t index = r.begin; index < r.end; ++index) {
        const auto outer = static_cast<std::size_t>(index / inner_count);
        const auto inner = static_cast<std::size_t>(index % inner_count);
        work.push_back({outer, inner, inner + 1, line_start(outer)});
      }
    } else {
      for (std::uint64_t line = r.begin / inner_count; line < r.end / inner_count; ++line) {
        const auto outer = static_cast<std::size_t>(line);
        work.push_back({outer, 0, inner_count, line_start(outer)});
      }
    }
  }
  return work;
}

// Walks `item` in continuation order (WalkLine), point i solved by solve_at(outer, i,
// start). When `proceed` stops it, returns the rest of the item (from the point not
// walked on, with the state it would have started from); nullopt at its end.
template <class Start, class SolveAt, class Proceed>
std::optional<BasicSweepWorkItem<Start>> WalkSweepItem(const BasicSweepWorkItem<Start>& item,
                                                       ContinuationDirection continuation,
                                                       const Start& line_start,
                                                       const SolveAt& solve_at,
                                                       const Proceed& proceed) {
  const auto rest = WalkLine(
      item.inner_begin, item.inner_end, continuation, item.start, line_start,
      [&](std::size_t i, const Start& start) { return solve_at(item.outer_index, i, start); },
      proceed);
  if (!rest) return std::nullopt;
  // The rest from point i on: [i, end) forward, [begin, i] backward.
  const auto& [i, start] = *rest;
  return continuation == ContinuationDirection::kBackward
             ? BasicSweepWorkItem<Start>{item.outer_index, item.inner_begin, i + 1, start}
             : BasicSweepWorkItem<Start>{item.outer_index, i, item.inner_end, start};
}

class SweepPlan {
 public:
  // What a sweep executor needs to know of a plan (server/src/sweep_executor.h).
  using Start = State;
  using WorkItem = SweepWorkItem;
  using PointInputs = SweepPointInputs;

  // Checks the whole spec and throws InvalidInputError naming every problem with the
  // request's paths: "inner.values[3]", "inner.range.steps", "outer.parameter" (an outer
  // axis over the same input as the inner one, both forms of the amplitude, a force
  // parameter with torques or a torque with forces), "points[2]", "continuation" (with
  // the initial state on the inner axis), "threads", the steady options, and an input
  // that is NaN or infinite at every point. Other per-point problems (a value the model
  // rejects) are the point's, not the plan's.
  explicit SweepPlan(SweepSpec spec);

  const SweepSpec& spec() const { return spec_; }
  std::size_t inner_count() const { return inner_values_.size(); }
  std::size_t outer_count() const { return outer_values_.size(); }
  std::uint64_t grid_size() const;
  std::uint64_t selected_size() const { return selected_size_; }
  bool two_dimensional() const { return spec_.outer.has_value(); }
  const std::vector<double>& inner_values() const { return inner_values_; }
  const std::vector<double>& outer_values() const { return outer_values_; }

  // The work, in the order it should be started.
  const std::vector<SweepWorkItem>& work() const { return work_; }

  // Point (outer, inner), starting from `start`.
  SweepPointInputs Point(std::size_t outer_index, std::size_t inner_index,
                         const State& start) const;

  // Solves one point; returns the state continuation starts the next point of the line
  // from (the point's last strobe state), or nullopt when it has none (the next point
  // then starts from the line's start state, as in RunSweep before).
  using PointSolver = std::function<std::optional<State>(const SweepPointInputs&)>;
  // Asked before each point: false stops the walk there.
  using Proceed = std::function<bool()>;

  // Walks `item` in continuation order. When `proceed` stops it, returns the rest of
  // the item (from the point not walked on, with the state it would have started from),
  // which may be walked later, by anyone, with the same results; nullopt when the item
  // was walked to its end.
  std::optional<SweepWorkItem> Walk(const SweepWorkItem& item, const PointSolver& solve,
                                    const Proceed& proceed) const;

 private:
  State LineStart(std::size_t outer_index) const;
  void RejectNonFiniteInputs() const;

  SweepSpec spec_;
  std::vector<double> inner_values_;
  std::vector<double> outer_values_;  // {0} for a 1-D sweep
  std::vector<SweepWorkItem> work_;
  std::uint64_t selected_size_ = 0;
};

}  // namespace gearrattle::core
