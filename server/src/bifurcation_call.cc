// Bifurcation: a brute-force bifurcation diagram streamed value by value, in the order
// the passes visit them (core's WalkBifurcationDiagram), on one pool thread. Each value
// goes through the Lyapunov cache under the key of its own inputs, the state carried to
// it included, so a cached value is exactly what the diagram would have computed (the
// same rule as a Sweep under continuation). A value the model rejects is streamed with
// its violations and the pass goes on from its start state.
#include <exception>
#include <string>
#include <utility>

#include "cache/cache_key.h"
#include "gearrattle/bifurcation.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/diagram_call.h"
#include "src/lyapunov_cache.h"

namespace gearrattle::server {
namespace {

class BifurcationCall final : public DiagramCall {
 public:
  BifurcationCall(ServiceContext* service, const v1::BifurcationRequest& request)
      : DiagramCall(service) {
    Start([&] { Prepare(request); });
  }

 private:
  void Prepare(const v1::BifurcationRequest& request) {
    spec_ = ToBifurcationSpec(request, FromProto(request.model()));
    core::ViolationCollector violations;
    spec_.CheckInto(&violations);  // the axis, the options (and so the limits' inputs)
    violations.ThrowIfAny();
    CheckDiagramLimits(spec_, service()->limits);
    const std::uint64_t values = spec_.sweep.inner.size();
    total_ = spec_.direction == core::DiagramDirection::kBoth ? 2 * values : values;
  }

  grpc::Status Compute() override {
    core::WalkBifurcationDiagram(
        spec_, [this](const core::DiagramValueInputs& value) { return Solve(value); },
        [this] { return !cancelled(); });
    return Finished("");
  }

  std::optional<core::State> Solve(const core::DiagramValueInputs& value) {
    v1::DiagramPoint point = PointOf(value);
    core::Model model;
    try {
      model = core::ResolveModel(value.gear_pair, value.loading, value.damping_law).model;
    } catch (const core::InvalidInputError& error) {
      SendInvalid(std::move(point), error);
      return std::nullopt;
    }
    std::string key = LyapunovCacheKey(model, value.attractor, service()->cache_salt);
    AttractorLookup lookup =
        ComputeLyapunovCached(&service()->cache, key, model, value.attractor, &cancel_token());
    std::optional<core::State> next;
    if (lookup.result.outcome() == v1::RUN_OUTCOME_COMPLETED) {
      next = core::State{lookup.result.final_state().x_m(), lookup.result.final_state().v_m_s()};
    }
    if (!SendAnswer(std::move(point), std::move(key), std::move(lookup))) return std::nullopt;
    return next;
  }

  core::BifurcationSpec spec_;
};

}  // namespace

grpc::ServerWriteReactor<v1::DiagramPoint>* StartBifurcationCall(
    ServiceContext* service, const v1::BifurcationRequest& request) {
  if (request.has_system() || request.has_driveline()) return StartSystemBifurcationCall(service, request);
  return new BifurcationCall(service, request);
}

}  // namespace gearrattle::server
