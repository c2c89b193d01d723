// SteadyState and PeriodicOrbit for a coupled system (the request's `system`), and
// SteadyState for a driveline (`driveline`, resolved into its system): validated on the
// gRPC thread, computed on the pool through the cache, answered in `system_result` (and
// a driveline's in `driveline_result`, read off the system's result on every answer,
// cached or not: it costs microseconds and keeps one cached value per system).
#include <optional>
#include <string>
#include <utility>

#include "cache/cache_key.h"
#include "gearrattle/driveline.h"
#include "gearrattle/system.h"
#include "gearrattle/system_continuation.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/pooled_unary_call.h"
#include "src/system_steady_cache.h"

namespace gearrattle::server {
namespace {

// What both calls share: the system, the key and the answer from a lookup.
class SystemOrbitCall : public PooledUnaryCall {
 protected:
  SystemOrbitCall(ServiceContext* service, std::string_view method,
                  v1::SteadyStateResponse* response)
      : PooledUnaryCall(service, method), response_(response) {}

  // The system checked under the server's limits (every bad field before the key).
  void SetSystem(const v1::SystemSpec& spec) {
    system_ = FromProto(spec);
    core::ValidateSystem(system_, service()->limits.system);
  }
  void SetKey(std::string key) {
    key_ = std::move(key);
    log().set_cache_key(key_);
  }

  grpc::Status Answer(SystemSteadyLookup lookup) {
    *response_->mutable_system_result() = std::move(lookup.result);
    Complete(response_);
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

  // What a call adds to the answer once the system's result is in it.
  virtual void Complete(v1::SteadyStateResponse* /*response*/) {}

  std::optional<grpc::Status> AnswerWithoutPool() override {
    std::optional<SystemSteadyLookup> lookup =
        LookUpSystemInMemory(&service()->cache, key_, service()->metrics);
    if (!lookup) return std::nullopt;
    return Answer(std::move(*lookup));
  }

  v1::SteadyStateResponse* const response_;  // owned by gRPC, alive until OnDone
  core::SystemModel system_;
  std::string key_;
};

// A steady state of a system (given, or a driveline's): its options checked under the
// server's limits, the key, the computation through the cache.
class SteadyCall : public SystemOrbitCall {
 protected:
  using SystemOrbitCall::SystemOrbitCall;

  void SetSteadyOptions(core::SystemSteadyOptions options) {
    options_ = std::move(options);
    core::ViolationCollector violations;
    options_.CheckInto(&violations, system_.size());
    violations.ThrowIfAny();
    CheckSystemSteadyLimits(options_, service()->limits);
    SetKey(SystemSteadyStateCacheKey(system_, options_, service()->cache_salt));
  }

 private:
  grpc::Status Compute() override {
    return Answer(SolveSystemSteadyStateCached(&service()->cache, key_, system_, options_,
                                               cancel_token(), service()->metrics));
  }

  core::SystemSteadyOptions options_;
};

class SystemSteadyStateCall final : public SteadyCall {
 public:
  SystemSteadyStateCall(ServiceContext* service, const v1::SteadyStateRequest& request,
                        v1::SteadyStateResponse* response)
      : SteadyCall(service, "SteadyState", response) {
    Start([&] {
      SetSystem(request.system());
      SetSteadyOptions(ToSystemSteadyOptions(request.options(), request.system()));
    });
  }
};

class DrivelineSteadyStateCall final : public SteadyCall {
 public:
  DrivelineSteadyStateCall(ServiceContext* service, const v1::SteadyStateRequest& request,
                           v1::SteadyStateResponse* response)
      : SteadyCall(service, "SteadyState", response) {
    Start([&] {
      driveline_ = FromProto(request.driveline());
      resolved_ = core::ResolveDriveline(driveline_, this->service()->limits.system);
      system_ = resolved_.system;
      core::ValidateSystem(system_, this->service()->limits.system);
      SetSteadyOptions(ToDrivelineSteadyOptions(request.options(), request.driveline(), resolved_));
    });
  }

 private:
  void Complete(v1::SteadyStateResponse* response) override {
    ToProto(system_, response->mutable_resolved_system());
    AddDrivelineResult(driveline_, resolved_, response->system_result(),
                       response->mutable_driveline_result());
  }

  core::DrivelineModel driveline_;
  core::ResolvedDriveline resolved_;
};

class SystemPeriodicOrbitCall final : public SystemOrbitCall {
 public:
  SystemPeriodicOrbitCall(ServiceContext* service, const v1::PeriodicOrbitRequest& request,
                          v1::SteadyStateResponse* response)
      : SystemOrbitCall(service, "PeriodicOrbit", response) {
    Start([&] {
      SetSystem(request.system());
      options_ = ToSystemShootingOptions(request.options(), request.system());
      core::ViolationCollector violations;
      options_.CheckInto(&violations, system_.size());
      violations.ThrowIfAny();
      SetKey(SystemPeriodicOrbitCacheKey(system_, options_, this->service()->cache_salt));
    });
  }

 private:
  grpc::Status Compute() override {
    return Answer(SolveSystemThroughCache(
        &service()->cache, key_,
        [this](const core::CancellationToken* token) {
          return core::FindSystemPeriodicOrbit(system_, options_, token);
        },
        cancel_token(), service()->metrics));
  }

  core::SystemShootingOptions options_;
};

}  // namespace

grpc::ServerUnaryReactor* StartSystemSteadyStateCall(ServiceContext* service,
                                                     const v1::SteadyStateRequest& request,
                                                     v1::SteadyStateResponse* response) {
  return new SystemSteadyStateCall(service, request, response);
}

grpc::ServerUnaryReactor* StartDrivelineSteadyStateCall(ServiceContext* service,
                                                        const v1::SteadyStateRequest& request,
                                                        v1::SteadyStateResponse* response) {
  return new DrivelineSteadyStateCall(service, request, response);
}

grpc::ServerUnaryReactor* StartSystemPeriodicOrbitCall(ServiceContext* service,
                                                       const v1::PeriodicOrbitRequest& request,
                                                       v1::SteadyStateResponse* response) {
  return new SystemPeriodicOrbitCall(service, request, response);
}

}  // namespace gearrattle::server
