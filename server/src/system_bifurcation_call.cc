// Bifurcation for a coupled system (the request's `system`): the diagram streamed value by
// value in the order core's WalkSystemBifurcationDiagram visits them, on one pool thread,
// each value through the Lyapunov cache under the key a Lyapunov call of that system and
// start would use (so a cached value is exactly what the diagram would compute). A value
// where the system is invalid is streamed with its violations and the pass goes on from
// its start state.
#include <string>
#include <utility>

#include "cache/cache_key.h"
#include "gearrattle/system_bifurcation.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/diagram_call.h"
#include "src/lyapunov_cache.h"

namespace gearrattle::server {
namespace {

class SystemBifurcationCall final : public DiagramCall {
 public:
  SystemBifurcationCall(ServiceContext* service, const v1::BifurcationRequest& request)
      : DiagramCall(service) {
    Start([&] {
      spec_ = ToSystemBifurcationSpec(WithResolvedSystem(request, this->service()->limits.system));
      core::ValidateSystem(spec_.system, this->service()->limits.system);
      core::ViolationCollector violations;
      spec_.CheckInto(&violations);
      violations.ThrowIfAny();
      CheckSystemDiagramLimits(spec_, this->service()->limits);
      const std::uint64_t values = spec_.axis.size();
      total_ = spec_.direction == core::DiagramDirection::kBoth ? 2 * values : values;
    });
  }

 private:
  grpc::Status Compute() override {
    core::WalkSystemBifurcationDiagram(
        spec_, [this](const core::SystemDiagramValue& value) { return Solve(value); },
        [this] { return !cancelled(); });
    return Finished("system ");
  }

  std::optional<std::vector<double>> Solve(const core::SystemDiagramValue& value) {
    v1::DiagramPoint point = PointOf(value);
    try {
      core::ValidateSystem(value.system, service()->limits.system);
    } catch (const core::InvalidInputError& error) {
      SendInvalid(std::move(point), error);
      return std::nullopt;
    }
    std::string key = SystemLyapunovCacheKey(value.system, value.attractor, service()->cache_salt);
    AttractorLookup lookup = ComputeAttractorCached(
        &service()->cache, key,
        [&value](const core::CancellationToken* token) {
          v1::AttractorResult message;
          ToProto(core::ComputeSystemLyapunov(value.system, value.attractor, token), &message);
          return message;
        },
        &cancel_token());
    std::optional<std::vector<double>> next;
    if (lookup.result.outcome() == v1::RUN_OUTCOME_COMPLETED) {
      next.emplace(lookup.result.final_system_state().begin(),
                   lookup.result.final_system_state().end());
    }
    if (!SendAnswer(std::move(point), std::move(key), std::move(lookup))) return std::nullopt;
    return next;
  }

  core::SystemBifurcationSpec spec_;
};

}  // namespace

grpc::ServerWriteReactor<v1::DiagramPoint>* StartSystemBifurcationCall(
    ServiceContext* service, const v1::BifurcationRequest& request) {
  return new SystemBifurcationCall(service, request);
}

}  // namespace gearrattle::server
