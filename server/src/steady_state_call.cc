// SteadyState and PeriodicOrbit: unary calls answered with an orbit
// (SteadyStateResponse), computed on the pool through the cache.
//
// The computation always keeps the orbit samples (they are part of the cached value,
// so that every later request for the key can have them); the answer parses them out of
// the value only when include_orbit. The envelopes and events, a few per period, always
// come.
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "cache/cache_key.h"
#include "gearrattle/periodic_orbit.h"
#include "gearrattle/steady_state.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/pooled_unary_call.h"
#include "src/steady_cache.h"

namespace gearrattle::server {
namespace {

// What both calls share: the response filled from a lookup.
class OrbitCall : public PooledUnaryCall {
 protected:
  OrbitCall(ServiceContext* service, std::string_view method, v1::SteadyStateResponse* response)
      : PooledUnaryCall(service, method), response_(response) {}

  grpc::Status Answer(SteadyLookup lookup) {
    *response_->mutable_result() = std::move(lookup.result);
    if (!lookup.value.ParseDetail(include_orbit_, response_->mutable_orbit())) {
      throw std::runtime_error("the orbit of cache entry " + key_ + " does not parse");
    }
    ToProto(resolved_, response_->mutable_model());
    response_->set_cache_key(key_);
    response_->set_cache_hit(lookup.cache_hit);
    log().set_cache(lookup.cache_hit ? "hit" : lookup.shared ? "shared" : "miss");
    log().set_detail(std::string("outcome=") +
                     v1::SteadyOutcome_Name(response_->result().outcome()));
    if (response_->result().outcome() == v1::STEADY_OUTCOME_CANCELLED) {
      return grpc::Status(grpc::StatusCode::CANCELLED, "the computation was cancelled");
    }
    return grpc::Status::OK;
  }

  // A result the cache holds in memory is answered on the gRPC thread.
  std::optional<grpc::Status> AnswerWithoutPool() override {
    std::optional<SteadyLookup> lookup =
        LookUpInMemory(&service()->cache, key_, service()->metrics);
    if (!lookup) return std::nullopt;
    return Answer(std::move(*lookup));
  }

  void set_key(std::string key) {
    key_ = std::move(key);
    log().set_cache_key(key_);
  }

  v1::SteadyStateResponse* const response_;  // owned by gRPC, alive until OnDone
  ResolvedInputs resolved_;
  std::string key_;
  bool include_orbit_ = false;
};

class SteadyStateCall final : public OrbitCall {
 public:
  SteadyStateCall(ServiceContext* service, const v1::SteadyStateRequest& request,
                  v1::SteadyStateResponse* response)
      : OrbitCall(service, "SteadyState", response) {
    Start([&] {
      resolved_ = ResolveModelSpec(request.model());
      options_ = ToSteadyStateOptions(request.options(), resolved_.inputs);
      // Every bad field is reported here: before the cache key (whose encoder rejects
      // non-finite values one at a time) and before queueing.
      core::ValidateSteadyState(resolved_.resolved.model, options_);
      CheckSteadyLimits(options_, this->service()->limits);
      set_key(SteadyStateCacheKey(resolved_.resolved.model, options_, this->service()->cache_salt));
      include_orbit_ = request.include_orbit();
    });
  }

 private:
  // A computation shared with other callers of the same key (single flight) stops only
  // if its owner is cancelled; a cancelled joiner stops waiting within ~10 ms.
  grpc::Status Compute() override {
    return Answer(SolveSteadyStateCached(&service()->cache, key_, resolved_.resolved.model,
                                         options_, cancel_token(), service()->metrics));
  }

  core::SteadyStateOptions options_;
};

class PeriodicOrbitCall final : public OrbitCall {
 public:
  PeriodicOrbitCall(ServiceContext* service, const v1::PeriodicOrbitRequest& request,
                    v1::SteadyStateResponse* response)
      : OrbitCall(service, "PeriodicOrbit", response) {
    Start([&] {
      resolved_ = ResolveModelSpec(request.model());
      options_ = ToShootingOptions(request.options(), resolved_.inputs);
      core::ViolationCollector violations;
      options_.CheckInto(&violations);
      violations.ThrowIfAny();
      CheckShootingLimits(options_, this->service()->limits);
      set_key(
          PeriodicOrbitCacheKey(resolved_.resolved.model, options_, this->service()->cache_salt));
      include_orbit_ = request.include_orbit();
    });
  }

 private:
  grpc::Status Compute() override {
    return Answer(SolveThroughCache(
        &service()->cache, key_,
        [this](const core::CancellationToken* token) {
          return core::FindPeriodicOrbit(resolved_.resolved.model, options_, token);
        },
        cancel_token(), service()->metrics));
  }

  core::ShootingOptions options_;
};

}  // namespace

grpc::ServerUnaryReactor* StartSteadyStateCall(ServiceContext* service,
                                               const v1::SteadyStateRequest& request,
                                               v1::SteadyStateResponse* response) {
  if (request.has_system()) return StartSystemSteadyStateCall(service, request, response);
  if (request.has_driveline()) return StartDrivelineSteadyStateCall(service, request, response);
  return new SteadyStateCall(service, request, response);
}

grpc::ServerUnaryReactor* StartPeriodicOrbitCall(ServiceContext* service,
                                                 const v1::PeriodicOrbitRequest& request,
                                                 v1::SteadyStateResponse* response) {
  if (request.has_system()) return StartSystemPeriodicOrbitCall(service, request, response);
  return new PeriodicOrbitCall(service, request, response);
}

}  // namespace gearrattle::server
