// Sweep for a coupled system (the request's `system`): steady states over one axis or a
// grid of two (inner varying fastest, index = outer_index * inner points + inner_index), in
// the forcing frequency, the excitation scale, a parameter named by its path (a
// clearance's stop, stiffness or damping, a matrix entry) or a coordinate's start
// (initial_state.q[i] / .v[i]: a grid over two starts is a basin of attraction). Solved in
// order on one pool thread (under continuation each inner line from its first point,
// each point from its neighbour's strobe state), each through the cache under the key
// SteadyState would use for that system and start, streamed as it finishes; `points`
// selects ranges of the grid (shards). A value where the system is invalid (a frequency
// <= 0, a lower stop above the upper, a matrix entry that leaves the mass indefinite) is
// streamed with its violations; a malformed request is rejected whole.
#include <algorithm>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cache/cache_key.h"
#include "gearrattle/sweep_plan.h"
#include "gearrattle/system.h"
#include "gearrattle/system_continuation.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/pooled_stream_call.h"
#include "src/system_steady_cache.h"

namespace gearrattle::server {
namespace {

constexpr std::size_t kQueuedPoints = 16;

class SystemSweepCall final : public PooledStreamCall<v1::SweepPoint> {
 public:
  SystemSweepCall(ServiceContext* service, const v1::SweepRequest& request)
      : PooledStreamCall(service, "Sweep", kQueuedPoints) {
    Start([&] { Prepare(request); });
  }

 private:
  void Prepare(const v1::SweepRequest& request) {
    system_ = FromProto(request.system());
    options_ = ToSystemSteadyOptions(request.options(), request.system());
    core::ValidateSystem(system_, service()->limits.system);
    core::ViolationCollector v;
    options_.CheckInto(&v, system_.size());
    inner_ = SystemParameterFromProto(request.inner().parameter(),
                                      request.inner().system_parameter(), system_, "inner", &v);
    const core::SweepAxis inner_axis = SystemAxisValues(request.inner());  // inner_ is what varies
    core::CheckAxisValues(inner_axis, "inner", &v);
    std::optional<core::SweepAxis> outer_axis;
    if (HasOuterAxis(request)) {
      outer_ = SystemParameterFromProto(request.outer().parameter(),
                                        request.outer().system_parameter(), system_, "outer", &v);
      outer_axis = SystemAxisValues(request.outer());
      core::CheckAxisValues(*outer_axis, "outer", &v);
      if (v.empty() && outer_->SetsSameAs(inner_)) {
        v.Add("outer.system_parameter", core::ToString(*outer_),
              "a parameter other than the inner axis's (both axes vary it)");
      }
    }
    switch (request.continuation()) {
      case v1::CONTINUATION_NONE: continuation_ = core::ContinuationDirection::kNone; break;
      case v1::CONTINUATION_FORWARD: continuation_ = core::ContinuationDirection::kForward; break;
      case v1::CONTINUATION_BACKWARD: continuation_ = core::ContinuationDirection::kBackward; break;
      default:
        v.Add("continuation", std::to_string(request.continuation()),
              "CONTINUATION_NONE, CONTINUATION_FORWARD or CONTINUATION_BACKWARD");
    }
    if (continuation_ != core::ContinuationDirection::kNone && inner_.IsInitialState()) {
      v.Add("continuation", v1::Continuation_Name(request.continuation()),
            "CONTINUATION_NONE when the inner axis is an initial state (continuation sets "
            "each point's start)");
    }
    v.ThrowIfAny();
    CheckSystemSweepLimits(inner_axis, outer_axis ? &*outer_axis : nullptr, options_,
                           service()->limits);
    inner_values_ = core::AxisValues(inner_axis);
    outer_values_ = outer_axis ? core::AxisValues(*outer_axis) : std::vector<double>{0.0};
    const std::uint64_t grid = inner_values_.size() * outer_values_.size();
    for (const v1::IndexRange& r : request.points()) points_.push_back({r.begin(), r.end()});
    core::CheckPointRanges(points_, grid, inner_values_.size(), continuation_, &v);
    v.ThrowIfAny();
    if (points_.empty()) points_.push_back({0, grid});
  }

  grpc::Status Compute() override {
    std::uint64_t total = 0, completed = 0;
    for (const core::IndexRange& r : points_) total += r.end - r.begin;
    const std::size_t inner_count = inner_values_.size();
    for (const core::IndexRange& range : points_) {
      // Whole inner lines under continuation (CheckPointRanges), so a line is walked
      // in its own order from the base start.
      for (std::uint64_t line_begin = range.begin; line_begin < range.end;) {
        const std::size_t outer = static_cast<std::size_t>(line_begin / inner_count);
        const std::uint64_t line_end =
            std::min<std::uint64_t>(range.end, (outer + 1) * std::uint64_t{inner_count});
        const std::size_t first = static_cast<std::size_t>(line_begin % inner_count);
        const std::size_t last = first + static_cast<std::size_t>(line_end - line_begin);
        // Each line from the base start, with the outer axis's entry when that is a start.
        core::SystemSteadyOptions start = options_;
        if (outer_) {
          core::StartAt(*outer_, outer_values_[outer], system_.size(), &start.initial_q,
                        &start.initial_v);
        }
        bool cancelled = false;
        core::WalkLine(
            first, last, continuation_, start, start,
            [&](std::size_t i, const core::SystemSteadyOptions& from) {
              return SolvePoint(outer, i, total, ++completed, from, &cancelled);
            },
            [&] { return !cancelled; });
        if (cancelled) return Cancelled();
        line_begin = line_end;
      }
    }
    log().set_detail("system points=" + std::to_string(completed));
    return grpc::Status::OK;
  }

  // Point (outer, inner) from `start` (the line's, with the outer axis applied, or the
  // previous point's under continuation). The next point's start when it converged under
  // continuation; `cancelled` when the stream was.
  std::optional<core::SystemSteadyOptions> SolvePoint(std::size_t outer, std::size_t inner,
                                                      std::uint64_t total, std::uint64_t completed,
                                                      const core::SystemSteadyOptions& start,
                                                      bool* cancelled) {
    const bool two_dimensional = outer_.has_value();
    v1::SweepPoint point;
    point.set_index(outer * inner_values_.size() + inner);
    point.set_inner_index(inner);
    point.set_inner_value(inner_values_[inner]);
    if (two_dimensional) {
      point.set_outer_index(outer);
      point.set_outer_value(outer_values_[outer]);
    }
    point.set_total(total);
    point.set_completed(completed);
    core::SystemModel system = core::SystemAt(system_, inner_, inner_values_[inner]);
    core::SystemSteadyOptions options = start;
    const int n = system.size();
    core::StartAt(inner_, inner_values_[inner], n, &options.initial_q, &options.initial_v);
    if (two_dimensional) system = core::SystemAt(system, *outer_, outer_values_[outer]);
    try {
      core::ValidateSystem(system, service()->limits.system);
      core::ViolationCollector v;
      options.CheckInto(&v, n);
      v.ThrowIfAny();
    } catch (const core::InvalidInputError& error) {
      ToProto(error.violations(), point.mutable_invalid());
      *cancelled = !Write(std::move(point));
      return std::nullopt;
    }
    const std::string key = SystemSteadyStateCacheKey(system, options, service()->cache_salt);
    SystemSteadyLookup lookup = SolveSystemSteadyStateCached(
        &service()->cache, key, system, options, &cancel_token(), service()->metrics);
    if (lookup.result.outcome() == v1::STEADY_OUTCOME_CANCELLED) {
      *cancelled = true;
      return std::nullopt;
    }
    std::optional<core::SystemSteadyOptions> next;
    if (continuation_ != core::ContinuationDirection::kNone && lookup.result.converged()) {
      const auto& z = lookup.result.strobe_state();
      const auto half = static_cast<std::ptrdiff_t>(n);
      next = start;
      next->initial_q.assign(z.begin(), z.begin() + half);
      next->initial_v.assign(z.begin() + half, z.end());
    }
    point.set_cache_key(key);
    point.set_cache_hit(lookup.cache_hit);
    *point.mutable_system_result() = std::move(lookup.result);
    *cancelled = !Write(std::move(point));
    return next;
  }

  static grpc::Status Cancelled() {
    return grpc::Status(grpc::StatusCode::CANCELLED, "the sweep was cancelled");
  }

  core::SystemModel system_;
  core::SystemSteadyOptions options_;
  core::SystemParameter inner_;
  std::optional<core::SystemParameter> outer_;
  core::ContinuationDirection continuation_ = core::ContinuationDirection::kNone;
  std::vector<double> inner_values_, outer_values_;
  std::vector<core::IndexRange> points_;
};

}  // namespace

grpc::ServerWriteReactor<v1::SweepPoint>* StartSystemSweepCall(ServiceContext* service,
                                                               const v1::SweepRequest& request) {
  return new SystemSweepCall(service, request);
}

}  // namespace gearrattle::server
