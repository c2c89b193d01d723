// Sweep for a coupled system (the request's `system`): steady states along one axis in
// the forcing frequency, the excitation scale or a parameter named by its path (a
// clearance's stop, stiffness or damping, a matrix entry), solved in order on one pool thread
// (under continuation each from its neighbour's strobe state), each through the cache
// under the key SteadyState would use for that system and start, streamed as it
// finishes. A value where the system is invalid (a frequency <= 0, a lower stop above
// the upper, a matrix entry that leaves the mass indefinite) is streamed with its
// violations; a malformed request is rejected whole.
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
    if (HasOuterAxis(request)) v.Add("outer", "an axis", "none for a system (one axis, inner)");
    if (!request.points().empty()) v.Add("points", "ranges", "none for a system (every point)");
    parameter_ = SystemParameterFromProto(request.inner().parameter(),
                                          request.inner().system_parameter(), system_, "inner", &v);
    const core::SweepAxis axis = SystemAxisValues(request.inner());  // parameter_ is what varies
    core::CheckAxisValues(axis, "inner", &v);
    switch (request.continuation()) {
      case v1::CONTINUATION_NONE: continuation_ = core::ContinuationDirection::kNone; break;
      case v1::CONTINUATION_FORWARD: continuation_ = core::ContinuationDirection::kForward; break;
      case v1::CONTINUATION_BACKWARD: continuation_ = core::ContinuationDirection::kBackward; break;
      default:
        v.Add("continuation", std::to_string(request.continuation()),
              "CONTINUATION_NONE, CONTINUATION_FORWARD or CONTINUATION_BACKWARD");
    }
    v.ThrowIfAny();
    CheckSystemSweepLimits(axis, options_, service()->limits);
    values_ = core::AxisValues(axis);
  }

  grpc::Status Compute() override {
    std::vector<std::size_t> order(values_.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
      order[i] = continuation_ == core::ContinuationDirection::kBackward ? order.size() - 1 - i : i;
    }
    core::SystemSteadyOptions options = options_;
    std::uint64_t completed = 0;
    for (const std::size_t i : order) {
      v1::SweepPoint point;
      point.set_index(i);
      point.set_inner_index(i);
      point.set_inner_value(values_[i]);
      point.set_total(values_.size());
      point.set_completed(++completed);
      const core::SystemModel system = core::SystemAt(system_, parameter_, values_[i]);
      try {
        core::ValidateSystem(system, service()->limits.system);
      } catch (const core::InvalidInputError& error) {
        ToProto(error.violations(), point.mutable_invalid());
        if (!Write(std::move(point))) return Cancelled();
        continue;
      }
      const std::string key = SystemSteadyStateCacheKey(system, options, service()->cache_salt);
      SystemSteadyLookup lookup = SolveSystemSteadyStateCached(
          &service()->cache, key, system, options, &cancel_token(), service()->metrics);
      if (lookup.result.outcome() == v1::STEADY_OUTCOME_CANCELLED) return Cancelled();
      if (continuation_ != core::ContinuationDirection::kNone && lookup.result.converged()) {
        const auto& z = lookup.result.strobe_state();
        const std::size_t n = static_cast<std::size_t>(system.size());
        options.initial_q.assign(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(n));
        options.initial_v.assign(z.begin() + static_cast<std::ptrdiff_t>(n), z.end());
      }
      point.set_cache_key(key);
      point.set_cache_hit(lookup.cache_hit);
      *point.mutable_system_result() = std::move(lookup.result);
      if (!Write(std::move(point))) return Cancelled();
    }
    log().set_detail("system points=" + std::to_string(completed));
    return grpc::Status::OK;
  }

  static grpc::Status Cancelled() {
    return grpc::Status(grpc::StatusCode::CANCELLED, "the sweep was cancelled");
  }

  core::SystemModel system_;
  core::SystemSteadyOptions options_;
  core::SystemParameter parameter_;
  core::ContinuationDirection continuation_ = core::ContinuationDirection::kNone;
  std::vector<double> values_;
};

}  // namespace

grpc::ServerWriteReactor<v1::SweepPoint>* StartSystemSweepCall(ServiceContext* service,
                                                               const v1::SweepRequest& request) {
  return new SystemSweepCall(service, request);
}

}  // namespace gearrattle::server
