#include "gearrattle/system_sweep_plan.h"

#include <utility>

namespace gearrattle::core {

SystemSweepPlan::SystemSweepPlan(SystemSweepSpec spec) : spec_(std::move(spec)) {
  if (spec_.outer_values.empty()) spec_.outer_values = {0.0};
  const std::uint64_t grid =
      static_cast<std::uint64_t>(spec_.inner_values.size()) * spec_.outer_values.size();
  ViolationCollector v;
  CheckPointRanges(spec_.points, grid, spec_.inner_values.size(), spec_.continuation, &v);
  v.ThrowIfAny();
  std::vector<IndexRange> selected = spec_.points;
  if (selected.empty()) selected.push_back({0, grid});
  for (const IndexRange& r : selected) selected_size_ += r.end - r.begin;
  work_ = LayOutSweepWork<SystemStart>(selected, spec_.inner_values.size(), spec_.continuation,
                                       [this](std::size_t outer) { return LineStart(outer); });
}

SystemStart SystemSweepPlan::LineStart(std::size_t outer_index) const {
  SystemStart start{spec_.steady.initial_q, spec_.steady.initial_v};
  if (spec_.outer && !spec_.driveline) {
    StartAt(*spec_.outer, spec_.outer_values[outer_index], spec_.system.size(), &start.q,
            &start.v);
  }
  return start;
}

SystemSweepPointInputs SystemSweepPlan::Point(std::size_t outer_index, std::size_t inner_index,
                                              const SystemStart& start) const {
  SystemSweepPointInputs point;
  point.index = static_cast<std::uint64_t>(outer_index) * spec_.inner_values.size() + inner_index;
  point.inner_index = inner_index;
  point.outer_index = outer_index;
  point.inner_value = spec_.inner_values[inner_index];
  point.outer_value = spec_.outer_values[outer_index];
  point.steady = spec_.steady;
  point.steady.initial_q = start.q;
  point.steady.initial_v = start.v;
  if (const std::optional<DrivelineSweepAxes>& d = spec_.driveline) {
    point.two_dimensional = d->outer.has_value();
    point.driveline = d->inner.At(d->driveline, point.inner_value);
    if (d->outer) point.driveline = d->outer->At(*point.driveline, point.outer_value);
    return point;
  }
  point.two_dimensional = spec_.outer.has_value();
  point.system = SystemAt(spec_.system, spec_.inner, point.inner_value);
  // An outer axis over a start is in `start` already (LineStart).
  if (spec_.outer) point.system = SystemAt(point.system, *spec_.outer, point.outer_value);
  StartAt(spec_.inner, point.inner_value, point.system.size(), &point.steady.initial_q,
          &point.steady.initial_v);
  return point;
}

std::optional<SystemSweepPlan::WorkItem> SystemSweepPlan::Walk(const WorkItem& item,
                                                               const PointSolver& solve,
                                                               const Proceed& proceed) const {
  return WalkSweepItem(
      item, spec_.continuation, LineStart(item.outer_index),
      [&](std::size_t outer, std::size_t inner, const SystemStart& start) {
        return solve(Point(outer, inner, start));
      },
      proceed);
}

}  // namespace gearrattle::core
