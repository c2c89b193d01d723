// Sweep: steady states over a 1-D or 2-D grid, streamed point by point as they finish.
//
// The grid, its checks, the continuation order and each point's inputs are core's
// SweepPlan, the same that core::RunSweep runs, so the numbers are RunSweep's; the
// SweepExecutor (sweep_executor.h) shares the work among the service's workers
// (SweepCall, sweep_call.h, the same call as a system's). This engine adds what only the
// service has: each point is solved through the steady-state
// cache (single flight with SteadyState calls; the start state is part of the key, so a
// cached point is exactly the point continuation would compute), and written to the
// stream. A point whose inputs the model rejects is streamed with its violations like
// any other; only a malformed request is rejected whole.
//
// Cache entries are shared with SteadyState: the same key and the same value, so a
// point's cache_key can be passed on to SteadyState with the point's inputs. A point
// reads only the result section of the value (steady_value.h), never the orbit.
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include "cache/cache_key.h"
#include "gearrattle/model.h"
#include "gearrattle/sweep_plan.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/steady_cache.h"
#include "src/sweep_call.h"

namespace gearrattle::server {
namespace {

class GearPairSweep {
 public:
  using Plan = core::SweepPlan;
  static constexpr const char* kName = "";

  explicit GearPairSweep(ServiceContext* service) : service_(service) {}

  core::SweepPlan MakePlan(const v1::SweepRequest& request) const {
    const ModelInputs base = FromProto(request.model());
    core::SweepSpec spec = ToSweepSpec(request, base);
    // The grid is counted before anything is built from it.
    CheckSweepLimits(spec, service_->limits);
    // The options, initial state and solver are the same for every point: checked (by
    // the plan) and held to the limits before any point is keyed.
    core::SweepPlan plan(std::move(spec));
    CheckSteadyLimits(plan.spec().steady, service_->limits);
    return plan;
  }

  bool Solve(const core::SweepPointInputs& inputs, const core::CancellationToken* cancel,
             v1::SweepPoint* point, std::optional<core::State>* next_start) const {
    point->set_index(inputs.index);
    point->set_inner_index(inputs.inner_index);
    point->set_outer_index(inputs.outer_index);
    point->set_inner_value(inputs.inner_value);
    point->set_outer_value(inputs.outer_value);
    core::ResolvedModel resolved;
    try {
      resolved = core::ResolveModel(inputs.gear_pair, inputs.loading, inputs.damping_law);
    } catch (const core::InvalidInputError& error) {
      ToProto(error.violations(), point->mutable_invalid());
      return true;
    }
    const std::string key =
        SteadyStateCacheKey(resolved.model, inputs.steady, service_->cache_salt);
    SteadyLookup lookup = SolveSteadyStateCached(&service_->cache, key, resolved.model,
                                                 inputs.steady, cancel, service_->metrics);
    const v1::SteadyResult& result = lookup.result;
    if (result.outcome() == v1::STEADY_OUTCOME_CANCELLED) return false;
    if (result.converged() && result.has_strobe()) {
      *next_start = core::State{result.strobe().x_m(), result.strobe().v_m_s()};
    }
    point->set_cache_key(key);
    point->set_cache_hit(lookup.cache_hit);
    *point->mutable_result() = std::move(lookup.result);
    return true;
  }

 private:
  ServiceContext* const service_;
};

}  // namespace

grpc::ServerWriteReactor<v1::SweepPoint>* StartSweepCall(ServiceContext* service,
                                                         const v1::SweepRequest& request) {
  if (request.has_system()) return StartSystemSweepCall(service, request);
  if (request.has_driveline()) return StartDrivelineSweepCall(service, request);
  return new SweepCall<GearPairSweep>(service, request);
}

}  // namespace gearrattle::server
