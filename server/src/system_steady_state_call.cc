// SteadyState for a coupled system (the request's `system`): validated on the gRPC
// thread, computed on the pool through the cache, answered in `system_result`.
#include <optional>
#include <string>
#include <utility>

#include "cache/cache_key.h"
#include "gearrattle/system.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/pooled_unary_call.h"
#include "src/system_steady_cache.h"

namespace gearrattle::server {
namespace {

class SystemSteadyStateCall final : public PooledUnaryCall {
 public:
  SystemSteadyStateCall(ServiceContext* service, const v1::SteadyStateRequest& request,
                        v1::SteadyStateResponse* response)
      : PooledUnaryCall(service, "SteadyState"), response_(response) {
    Start([&] {
      system_ = FromProto(request.system());
      options_ = ToSystemSteadyOptions(request.options(), request.system());
      // Every bad field before the key, as for a gear pair; the service's limits on N,
      // clearances and harmonics are part of what makes a system valid here.
      core::ValidateSystem(system_, this->service()->limits.system);
      core::ViolationCollector violations;
      options_.CheckInto(&violations, system_.size());
      violations.ThrowIfAny();
      CheckSystemSteadyLimits(options_, this->service()->limits);
      key_ = SystemSteadyStateCacheKey(system_, options_, this->service()->cache_salt);
      log().set_cache_key(key_);
    });
  }

 private:
  grpc::Status Answer(SystemSteadyLookup lookup) {
    *response_->mutable_system_result() = std::move(lookup.result);
    response_->set_cache_key(key_);
    response_->set_cache_hit(lookup.cache_hit);
    log().set_cache(lookup.cache_hit ? "hit" : lookup.shared ? "shared" : "miss");
    const v1::SteadyOutcome outcome = response_->system_result().outcome();
    log().set_detail(std::string("system outcome=") + v1::SteadyOutcome_Name(outcome));
    if (outcome == v1::STEADY_OUTCOME_CANCELLED) {
      return grpc::Status(grpc::StatusCode::CANCELLED, "the computation was cancelled");
    }
    return grpc::Status::OK;
  }

  std::optional<grpc::Status> AnswerWithoutPool() override {
    std::optional<SystemSteadyLookup> lookup =
        LookUpSystemInMemory(&service()->cache, key_, service()->metrics);
    if (!lookup) return std::nullopt;
    return Answer(std::move(*lookup));
  }

  grpc::Status Compute() override {
    return Answer(SolveSystemSteadyStateCached(&service()->cache, key_, system_, options_,
                                               cancel_token(), service()->metrics));
  }

  v1::SteadyStateResponse* const response_;  // owned by gRPC, alive until OnDone
  core::SystemModel system_;
  core::SystemSteadyOptions options_;
  std::string key_;
};

}  // namespace

grpc::ServerUnaryReactor* StartSystemSteadyStateCall(ServiceContext* service,
                                                     const v1::SteadyStateRequest& request,
                                                     v1::SteadyStateResponse* response) {
  return new SystemSteadyStateCall(service, request, response);
}

}  // namespace gearrattle::server
