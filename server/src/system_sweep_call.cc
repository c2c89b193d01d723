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
#include "gearrattle/driveline.h"
#include "gearrattle/driveline_parameter.h"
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

core::ContinuationDirection ContinuationOf(const v1::SweepRequest& request, core::ViolationCollector* v) {
  switch (request.continuation()) {
    case v1::CONTINUATION_NONE: return core::ContinuationDirection::kNone;
    case v1::CONTINUATION_FORWARD: return core::ContinuationDirection::kForward;
    case v1::CONTINUATION_BACKWARD: return core::ContinuationDirection::kBackward;
    default:
      v->Add("continuation", std::to_string(request.continuation()),
             "CONTINUATION_NONE, CONTINUATION_FORWARD or CONTINUATION_BACKWARD");
      return core::ContinuationDirection::kNone;
  }
}

void SetPlace(const core::SystemSweepPointInputs& inputs, v1::SweepPoint* point) {
  point->set_index(inputs.index);
  point->set_inner_index(inputs.inner_index);
  point->set_inner_value(inputs.inner_value);
  if (inputs.two_dimensional) {
    point->set_outer_index(inputs.outer_index);
    point->set_outer_value(inputs.outer_value);
  }
}

// The point's steady state through the cache, its strobe state carried on when it has
// 2N entries; false when cancelled.
bool SolveThroughCache(ServiceContext* service, const core::SystemModel& system,
                       const core::SystemSteadyOptions& steady, const core::CancellationToken* cancel,
                       v1::SweepPoint* point, std::optional<core::SystemStart>* next_start) {
  const int n = system.size();
  const std::string key = SystemSteadyStateCacheKey(system, steady, service->cache_salt);
  SystemSteadyLookup lookup =
      SolveSystemSteadyStateCached(&service->cache, key, system, steady, cancel, service->metrics);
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

// The checked axes' values and the selected points into the plan, under the limits (the
// plan checks the point ranges).
core::SystemSweepPlan FinishPlan(core::SystemSweepSpec spec, const v1::SweepRequest& request,
                                 const core::SweepAxis& inner_axis,
                                 const std::optional<core::SweepAxis>& outer_axis,
                                 const ServiceLimits& limits) {
  CheckSystemSweepLimits(inner_axis, outer_axis ? &*outer_axis : nullptr, spec.steady, limits);
  spec.inner_values = core::AxisValues(inner_axis);
  if (outer_axis) spec.outer_values = core::AxisValues(*outer_axis);
  for (const v1::IndexRange& r : request.points()) spec.points.push_back({r.begin(), r.end()});
  return core::SystemSweepPlan(std::move(spec));
}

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
    spec.continuation = ContinuationOf(request, &v);
    if (spec.continuation != core::ContinuationDirection::kNone && spec.inner.IsInitialState()) {
      v.Add("continuation", v1::Continuation_Name(request.continuation()),
            "CONTINUATION_NONE when the inner axis is an initial state (continuation sets "
            "each point's start)");
    }
    v.ThrowIfAny();
    return FinishPlan(std::move(spec), request, inner_axis, outer_axis, service_->limits);
  }

  bool Solve(const core::SystemSweepPointInputs& inputs, const core::CancellationToken* cancel,
             v1::SweepPoint* point, std::optional<core::SystemStart>* next_start) const {
    SetPlace(inputs, point);
    try {
      core::ValidateSystem(inputs.system, service_->limits.system);
      core::ViolationCollector v;
      inputs.steady.CheckInto(&v, inputs.system.size());
      v.ThrowIfAny();
    } catch (const core::InvalidInputError& error) {
      ToProto(error.violations(), point->mutable_invalid());
      return true;
    }
    return SolveThroughCache(service_, inputs.system, inputs.steady, cancel, point, next_start);
  }

 private:
  ServiceContext* const service_;
};

// A driveline's sweep: the same plan over driveline paths, each point resolved on its
// worker (a value the resolution rejects is that point's violations), solved through the
// cache under its resolved system's key, and described in physical terms.
class DrivelineSweep {
 public:
  using Plan = core::SystemSweepPlan;
  static constexpr const char* kName = "driveline ";

  explicit DrivelineSweep(ServiceContext* service) : service_(service) {}

  core::SystemSweepPlan MakePlan(const v1::SweepRequest& request) {
    const core::DrivelineModel base = FromProto(request.driveline());
    const core::ResolvedDriveline resolved = core::ResolveDriveline(base, service_->limits.system);  // the base point is valid
    core::ValidateSystem(resolved.system, service_->limits.system);
    spec_ = request.driveline();
    options_ = request.options();
    core::SystemSweepSpec spec;
    spec.steady = ToDrivelineSteadyOptions(options_, spec_, resolved);
    core::ViolationCollector v;
    spec.steady.CheckInto(&v, resolved.system.size());
    core::DrivelineSweepAxes axes{base, core::DrivelineParameter::Parse(request.inner().system_parameter(), base,
                                                                        "inner.system_parameter"),
                                  std::nullopt};
    const core::SweepAxis inner_axis = SystemAxisValues(request.inner());
    core::CheckAxisValues(inner_axis, "inner", &v);
    std::optional<core::SweepAxis> outer_axis;
    if (HasOuterAxis(request)) {
      axes.outer = core::DrivelineParameter::Parse(request.outer().system_parameter(), base,
                                                   "outer.system_parameter");
      outer_axis = SystemAxisValues(request.outer());
      core::CheckAxisValues(*outer_axis, "outer", &v);
      if (*axes.outer == axes.inner) {
        v.Add("outer.system_parameter", axes.outer->path(), "a parameter other than the inner axis's");
      }
    }
    spec.continuation = ContinuationOf(request, &v);
    v.ThrowIfAny();
    spec.driveline = std::move(axes);
    return FinishPlan(std::move(spec), request, inner_axis, outer_axis, service_->limits);
  }

  bool Solve(const core::SystemSweepPointInputs& inputs, const core::CancellationToken* cancel,
             v1::SweepPoint* point, std::optional<core::SystemStart>* next_start) const {
    SetPlace(inputs, point);
    core::ResolvedDriveline resolved;
    core::SystemSteadyOptions steady = inputs.steady;
    try {
      resolved = core::ResolveDriveline(*inputs.driveline, service_->limits.system);
      core::ValidateSystem(resolved.system, service_->limits.system);
      // The tolerance follows the point's own coordinate scale (a backlash may vary).
      steady = ToDrivelineSteadyOptions(options_, spec_, resolved);
      steady.initial_q = inputs.steady.initial_q;
      steady.initial_v = inputs.steady.initial_v;
    } catch (const core::InvalidInputError& error) {
      ToProto(error.violations(), point->mutable_invalid());
      return true;
    }
    if (!SolveThroughCache(service_, resolved.system, steady, cancel, point, next_start)) return false;
    AddDrivelineResult(*inputs.driveline, resolved, point->system_result(), point->mutable_driveline_result());
    return true;
  }

 private:
  ServiceContext* const service_;
  v1::DrivelineSpec spec_;    // the base (its solver)
  v1::SteadyOptions options_;
};

}  // namespace

grpc::ServerWriteReactor<v1::SweepPoint>* StartDrivelineSweepCall(ServiceContext* service,
                                                                  const v1::SweepRequest& request) {
  return new SweepCall<DrivelineSweep>(service, request);
}

grpc::ServerWriteReactor<v1::SweepPoint>* StartSystemSweepCall(ServiceContext* service,
                                                               const v1::SweepRequest& request) {
  return new SweepCall<SystemSweep>(service, request);
}

}  // namespace gearrattle::server
