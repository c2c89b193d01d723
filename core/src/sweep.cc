#include "gearrattle/sweep.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <unordered_map>
#include <utility>

#include "gearrattle/model.h"

namespace gearrattle::core {

SweepPoint SolveSweepPoint(const SweepPointInputs& inputs, const CancellationToken* cancel) {
  SweepPoint point;
  point.index = inputs.index;
  point.inner_index = inputs.inner_index;
  point.outer_index = inputs.outer_index;
  point.inner_value = inputs.inner_value;
  point.outer_value = inputs.outer_value;
  try {
    const ResolvedModel resolved = ResolveModel(inputs.gear_pair, inputs.loading, inputs.damping_law);
    point.result = SolveSteadyState(resolved.model, inputs.steady, cancel);
  } catch (const InvalidInputError& error) {
    point.valid = false;
    point.violations = error.violations();
  }
  return point;
}

SweepSummary RunSweep(const SweepSpec& spec, const CancellationToken* cancel,
                      const SweepCallback& on_point) {
  const SweepPlan plan(spec);
  const auto started = std::chrono::steady_clock::now();

  // Points land in slots assigned in index order; each slot is written by one worker.
  std::vector<SweepPoint> points(plan.selected_size());
  std::unordered_map<std::uint64_t, std::size_t> slot;
  for (const SweepWorkItem& item : plan.work()) {
    for (std::size_t i = item.inner_begin; i < item.inner_end; ++i) {
      const std::uint64_t index = static_cast<std::uint64_t>(item.outer_index) * plan.inner_count() + i;
      slot.emplace(index, slot.size());
    }
  }
  // Work items run in plan order, which is index order, so slots follow index order too.

  std::mutex callback_mutex;
  std::atomic<std::size_t> next_item{0};
  std::atomic<bool> cancelled{false};
  const SweepPlan::Proceed proceed = [&] {
    if (IsCancelled(cancel)) cancelled = true;
    return !cancelled.load();
  };
  const SweepPlan::PointSolver solve = [&](const SweepPointInputs& inputs) -> std::optional<State> {
    SweepPoint& point = points[slot.at(inputs.index)];
    point = SolveSweepPoint(inputs, cancel);
    if (point.result.outcome == SteadyOutcome::kCancelled) cancelled = true;
    if (on_point && !cancelled) {
      std::lock_guard lock(callback_mutex);
      on_point(point);
    }
    if (point.valid && point.result.converged() && !point.result.poincare_points.empty()) {
      return point.result.poincare_points.back();
    }
    return std::nullopt;
  };
  auto worker = [&] {
    for (;;) {
      const std::size_t item = next_item.fetch_add(1);
      if (item >= plan.work().size() || !proceed()) return;
      if (plan.Walk(plan.work()[item], solve, proceed).has_value()) return;  // cancelled
    }
  };

  const int thread_count = static_cast<int>(
      std::min<std::size_t>(static_cast<std::size_t>(spec.threads), plan.work().size()));
  if (thread_count <= 1) {
    worker();
  } else {
    std::vector<std::jthread> threads;
    threads.reserve(static_cast<std::size_t>(thread_count));
    for (int t = 0; t < thread_count; ++t) threads.emplace_back(worker);
  }
  SweepSummary summary;
  summary.points = std::move(points);
  summary.cancelled = cancelled || IsCancelled(cancel);
  summary.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace gearrattle::core
