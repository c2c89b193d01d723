// Lyapunov for a coupled system (the request's `system`): all 2N exponents and the
// verdict, validated on the gRPC thread, computed on the pool through the cache.
#include <string>
#include <utility>

#include "cache/cache_key.h"
#include "gearrattle/system.h"
#include "gearrattle/system_lyapunov.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/lyapunov_cache.h"
#include "src/pooled_unary_call.h"

namespace gearrattle::server {
namespace {

class SystemLyapunovCall final : public PooledUnaryCall {
 public:
  SystemLyapunovCall(ServiceContext* service, const v1::LyapunovRequest& request,
                     v1::LyapunovResponse* response)
      : PooledUnaryCall(service, "Lyapunov"), response_(response) {
    Start([&] {
      const v1::LyapunovRequest resolved = WithResolvedSystem(request, this->service()->limits.system);
      system_ = FromProto(resolved.system());
      options_ = ToSystemLyapunovOptions(resolved.options(), resolved.system());
      core::ValidateSystem(system_, this->service()->limits.system);
      core::ViolationCollector violations;
      options_.CheckInto(&violations, system_.size());
      violations.ThrowIfAny();
      CheckSystemLyapunovLimits(options_, system_.size(), this->service()->limits);
      key_ = SystemLyapunovCacheKey(system_, options_, this->service()->cache_salt);
      log().set_cache_key(key_);
    });
  }

 private:
  grpc::Status Compute() override {
    AttractorLookup lookup = ComputeAttractorCached(
        &service()->cache, key_,
        [this](const core::CancellationToken* token) {
          v1::AttractorResult message;
          ToProto(core::ComputeSystemLyapunov(system_, options_, token), &message);
          return message;
        },
        cancel_token());
    *response_->mutable_result() = std::move(lookup.result);
    response_->set_cache_key(key_);
    response_->set_cache_hit(lookup.cache_hit);
    log().set_cache(lookup.cache_hit ? "hit" : lookup.shared ? "shared" : "miss");
    log().set_detail("system verdict=" + v1::AttractorVerdict_Name(response_->result().verdict()));
    if (response_->result().outcome() == v1::RUN_OUTCOME_CANCELLED) {
      return grpc::Status(grpc::StatusCode::CANCELLED, "the Lyapunov exponents were cancelled");
    }
    return grpc::Status::OK;
  }

  v1::LyapunovResponse* const response_;  // owned by gRPC, alive until OnDone
  core::SystemModel system_;
  core::SystemLyapunovOptions options_;
  std::string key_;
};

}  // namespace

grpc::ServerUnaryReactor* StartSystemLyapunovCall(ServiceContext* service,
                                                  const v1::LyapunovRequest& request,
                                                  v1::LyapunovResponse* response) {
  return new SystemLyapunovCall(service, request, response);
}

}  // namespace gearrattle::server
