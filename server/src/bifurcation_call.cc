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
#include "src/lyapunov_cache.h"
#include "src/pooled_stream_call.h"

namespace gearrattle::server {
namespace {

// A point holds at most max_strobe_points strobe points (1.6 MB): a couple queued.
constexpr std::size_t kQueuedMessages = 4;

class BifurcationCall final : public PooledStreamCall<v1::DiagramPoint> {
 public:
  BifurcationCall(ServiceContext* service, const v1::BifurcationRequest& request)
      : PooledStreamCall(service, "Bifurcation", kQueuedMessages) {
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
    log().set_cache(std::to_string(cache_hits_) + "/" + std::to_string(written_));
    log().set_detail("points=" + std::to_string(written_) + "/" + std::to_string(total_));
    if (cancelled()) return grpc::Status(grpc::StatusCode::CANCELLED, "the diagram was cancelled");
    return grpc::Status::OK;
  }

  std::optional<core::State> Solve(const core::DiagramValueInputs& value) {
    v1::DiagramPoint point;
    point.set_index(value.index);
    point.set_value_index(value.value_index);
    point.set_direction(ToProto(value.direction));
    point.set_value(value.value);
    point.set_total(total_);
    core::Model model;
    try {
      model = core::ResolveModel(value.gear_pair, value.loading, value.damping_law).model;
    } catch (const core::InvalidInputError& error) {
      ToProto(error.violations(), point.mutable_invalid());
      Send(std::move(point));
      return std::nullopt;
    }
    const std::string key = LyapunovCacheKey(model, value.attractor, service()->cache_salt);
    AttractorLookup lookup =
        ComputeLyapunovCached(&service()->cache, key, model, value.attractor, &cancel_token());
    if (lookup.result.outcome() == v1::RUN_OUTCOME_CANCELLED) return std::nullopt;
    std::optional<core::State> next;
    if (lookup.result.outcome() == v1::RUN_OUTCOME_COMPLETED) {
      next = core::State{lookup.result.final_state().x_m(), lookup.result.final_state().v_m_s()};
    }
    point.set_cache_key(key);
    point.set_cache_hit(lookup.cache_hit);
    if (lookup.cache_hit) ++cache_hits_;
    *point.mutable_result() = std::move(lookup.result);
    Send(std::move(point));
    return next;
  }

  void Send(v1::DiagramPoint point) {
    if (Write(std::move(point))) ++written_;
  }

  core::BifurcationSpec spec_;
  std::uint64_t total_ = 0;
  std::uint64_t written_ = 0;
  std::uint64_t cache_hits_ = 0;
};

}  // namespace

grpc::ServerWriteReactor<v1::DiagramPoint>* StartBifurcationCall(
    ServiceContext* service, const v1::BifurcationRequest& request) {
  return new BifurcationCall(service, request);
}

}  // namespace gearrattle::server
