// Lyapunov: the exponents and verdict of the attractor the model settles on, computed on
// the pool through the cache (a pure function of the resolved request).
#include <string>
#include <utility>

#include "cache/cache_key.h"
#include "gearrattle/lyapunov.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/lyapunov_cache.h"
#include "src/pooled_unary_call.h"

namespace gearrattle::server {
namespace {

class LyapunovCall final : public PooledUnaryCall {
 public:
  LyapunovCall(ServiceContext* service, const v1::LyapunovRequest& request,
               v1::LyapunovResponse* response)
      : PooledUnaryCall(service, "Lyapunov"), response_(response) {
    Start([&] {
      resolved_ = ResolveModelSpec(request.model());
      options_ = ToLyapunovOptions(request.options(), resolved_.inputs);
      core::ViolationCollector violations;
      options_.CheckInto(&violations);
      violations.ThrowIfAny();
      CheckLyapunovLimits(options_, this->service()->limits);
      key_ = LyapunovCacheKey(resolved_.resolved.model, options_, this->service()->cache_salt);
      log().set_cache_key(key_);
    });
  }

 private:
  grpc::Status Compute() override {
    AttractorLookup lookup = ComputeLyapunovCached(&service()->cache, key_,
                                                   resolved_.resolved.model, options_,
                                                   cancel_token());
    *response_->mutable_result() = std::move(lookup.result);
    ToProto(resolved_, response_->mutable_model());
    response_->set_cache_key(key_);
    response_->set_cache_hit(lookup.cache_hit);
    log().set_cache(lookup.cache_hit ? "hit" : lookup.shared ? "shared" : "miss");
    log().set_detail("verdict=" + v1::AttractorVerdict_Name(response_->result().verdict()));
    if (response_->result().outcome() == v1::RUN_OUTCOME_CANCELLED) {
      return grpc::Status(grpc::StatusCode::CANCELLED, "the Lyapunov exponents were cancelled");
    }
    return grpc::Status::OK;
  }

  v1::LyapunovResponse* const response_;  // owned by gRPC, alive until OnDone
  ResolvedInputs resolved_;
  core::LyapunovOptions options_;
  std::string key_;
};

}  // namespace

grpc::ServerUnaryReactor* StartLyapunovCall(ServiceContext* service,
                                            const v1::LyapunovRequest& request,
                                            v1::LyapunovResponse* response) {
  if (request.has_system() || request.has_driveline()) return StartSystemLyapunovCall(service, request, response);
  return new LyapunovCall(service, request, response);
}

}  // namespace gearrattle::server
