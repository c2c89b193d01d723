// Sweep for a coupled system (the request's `system`): steady states over one axis or a
// grid of two (inner varying fastest, index = outer_index * inner points + inner_index), in
// the forcing frequency, the excitation scale, a parameter named by its path (a
// clearance's stop, stiffness or damping, a matrix entry) or a coordinate's start
// (initial_state.q[i] / .v[i]: a grid over two starts is a basin of attraction). The plan
// is core's SystemSweepPlan, its work shared among the service's workers as a gear pair's
// (SweepCall, sweep_call.h): under continuation each inner line from its first point, each
// point from its neighbour's strobe state; each point through the cache under the key
// SteadyState would use for that system and start, streamed as it finishes; `points`
// selects ranges of the grid (shards). A value where the system is invalid (a frequency
// <= 0, a lower stop above the upper, a matrix entry that leaves the mass indefinite) is
// streamed with its violations; a malformed request is rejected whole.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cache/cache_key.h"
#include "gearrattle/sweep_plan.h"
#include "gearrattle/system.h"
#include "gearrattle/system_continuation.h"
#include "gearrattle/system_sweep_plan.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/sweep_call.h"
#include "src/system_steady_cache.h"

namespace gearrattle::server {
namespace {

class SystemSweep {
 public:
  using Plan = core::SystemSweepPlan;
  static constexpr const char* kName = "system ";

  explicit SystemSweep(ServiceContext* service) : service_(service) {}

  core::SystemSweepPlan MakePlan(const v1::SweepRequest& request) const {
    core::SystemSweepSpec spec;
    spec.system = FromProto(request.system());
    spec.steady = ToSystemSteadyOptions(request.options(), request.system());
    core::ValidateSystem(spec.system, service_->limits.system);
    core::ViolationCollector v;
    spec.steady.CheckInto(&v, spec.system.size());
    spec.inner = SystemParameterFromProto(request.inner().parameter(),
                                          request.inner().system_parameter(), spec.system,
                                          "inner", &v);
    const core::SweepAxis inner_axis = SystemAxisValues(request.inner());  // spec.inner says what varies
    core::CheckAxisValues(inner_axis, "inner", &v);
    std::optional<core::SweepAxis> outer_axis;
    if (HasOuterAxis(request)) {
      spec.outer = SystemParameterFromProto(request.outer().parameter(),
                                            request.outer().system_parameter(), spec.system,
                                            "outer", &v);
      outer_axis = SystemAxisValues(request.outer());
      core::CheckAxisValues(*outer_axis, "outer", &v);
      if (v.empty() && spec.outer->SetsSameAs(spec.inner)) {
        v.Add("outer.system_parameter", core::ToString(*spec.outer),
              "a parameter other than the inner axis's (both axes vary it)");
      }
    }
    switch (request.continuation()) {
      case v1::CONTINUATION_NONE: spec.continuation = core::ContinuationDirection::kNone; break;
      case v1::CONTINUATION_FORWARD: spec.continuation = core::ContinuationDirection::kForward; break;
      case v1::CONTINUATION_BACKWARD: spec.continuation = core::ContinuationDirection::kBackward; break;
      default:
        v.Add("continuation", std::to_string(request.continuation()),
              "CONTINUATION_NONE, CONTINUATION_FORWARD or CONTINUATION_BACKWARD");
    }
    if (spec.continuation != core::ContinuationDirection::kNone && spec.inner.IsInitialState()) {
      v.Add("continuation", v1::Continuation_Name(request.continuation()),
            "CONTINUATION_NONE when the inner axis is an initial state (continuation sets "
            "each point's start)");
    }
    v.ThrowIfAny();
    CheckSystemSweepLimits(inner_axis, outer_axis ? &*outer_axis : nullptr, spec.steady,
                           service_->limits);
    spec.inner_values = core::AxisValues(inner_axis);
    if (outer_axis) spec.outer_values = core::AxisValues(*outer_axis);
    for (const v1::IndexRange& r : request.points()) spec.points.push_back({r.begin(), r.end()});
    return core::SystemSweepPlan(std::move(spec));  // checks the point ranges
  }

  bool Solve(const core::SystemSweepPointInputs& inputs, const core::CancellationToken* cancel,
             v1::SweepPoint* point, std::optional<core::SystemStart>* next_start) const {
    point->set_index(inputs.index);
    point->set_inner_index(inputs.inner_index);
    point->set_inner_value(inputs.inner_value);
    if (inputs.two_dimensional) {
      point->set_outer_index(inputs.outer_index);
      point->set_outer_value(inputs.outer_value);
    }
    const int n = inputs.system.size();
    try {
      core::ValidateSystem(inputs.system, service_->limits.system);
      core::ViolationCollector v;
      inputs.steady.CheckInto(&v, n);
      v.ThrowIfAny();
    } catch (const core::InvalidInputError& error) {
      ToProto(error.violations(), point->mutable_invalid());
      return true;
    }
    const std::string key =
        SystemSteadyStateCacheKey(inputs.system, inputs.steady, service_->cache_salt);
    SystemSteadyLookup lookup = SolveSystemSteadyStateCached(
        &service_->cache, key, inputs.system, inputs.steady, cancel, service_->metrics);
    if (lookup.result.outcome() == v1::STEADY_OUTCOME_CANCELLED) return false;
    if (lookup.result.converged() && lookup.result.strobe_state_size() == 2 * n) {
      const auto& z = lookup.result.strobe_state();
      const auto half = static_cast<std::ptrdiff_t>(n);
      *next_start = core::SystemStart{std::vector<double>(z.begin(), z.begin() + half),
                                      std::vector<double>(z.begin() + half, z.end())};
    }
    point->set_cache_key(key);
    point->set_cache_hit(lookup.cache_hit);
    *point->mutable_system_result() = std::move(lookup.result);
    return true;
  }

 private:
  ServiceContext* const service_;
};

}  // namespace

grpc::ServerWriteReactor<v1::SweepPoint>* StartSystemSweepCall(ServiceContext* service,
                                                               const v1::SweepRequest& request) {
  return new SweepCall<SystemSweep>(service, request);
}

}  // namespace gearrattle::server
