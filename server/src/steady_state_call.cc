// SteadyState: a unary call whose computation runs on the pool, through the cache.
//
// The computation always keeps the orbit samples (they are part of the cached value,
// so that every later request for the key can have them); the answer parses them out of
// the value only when include_orbit. The envelopes and events, a few per period, always
// come.
#include <exception>
#include <stdexcept>
#include <string>
#include <utility>

#include "cache/cache_key.h"
#include "gearrattle/steady_state.h"
#include "src/call_tracker.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/request_log.h"
#include "src/status.h"
#include "src/steady_cache.h"

namespace gearrattle::server {
namespace {

class SteadyStateCall final : public grpc::ServerUnaryReactor {
 public:
  SteadyStateCall(ServiceContext* service, const v1::SteadyStateRequest& request,
                  v1::SteadyStateResponse* response)
      : service_(service), response_(response), log_("SteadyState", service->metrics),
        tracked_(&service->tracker, [this] { cancel_.Cancel(); }) {
    if (!tracked_.admitted()) {
      Complete(DrainingStatus());
      return;
    }
    try {
      resolved_ = ResolveModelSpec(request.model());
      options_ = ToSteadyStateOptions(request.options(), resolved_.inputs);
      // Every bad field is reported here, on the gRPC thread: before the cache key (whose
      // encoder rejects non-finite values one at a time) and before queueing.
      core::ValidateSteadyState(resolved_.resolved.model, options_);
      CheckSteadyLimits(options_, service_->limits);
      key_ = SteadyStateCacheKey(resolved_.resolved.model, options_, service_->cache_salt);
      log_.set_cache_key(key_);
      include_orbit_ = request.include_orbit();
    } catch (...) {
      Complete(ToGrpcStatus(std::current_exception()));
      return;
    }
    if (!service_->pool.TrySubmit([this] { Run(); })) {
      Complete(PoolFullStatus());
    }
  }

  // Deadline or client cancel. A computation shared with other callers of the same key
  // (single flight) stops only if its owner is cancelled; a cancelled joiner stops
  // waiting within ~10 ms and leaves the owner computing for the others.
  void OnCancel() override { cancel_.Cancel(); }
  void OnDone() override {
    tracked_.Release();  // before destruction starts: see TrackedCall
    delete this;
  }

 private:
  void Run() {
    grpc::Status status;
    try {
      SteadyLookup lookup =
          SolveSteadyStateCached(&service_->cache, key_, resolved_.resolved.model, options_,
                                 &cancel_, service_->metrics);
      *response_->mutable_result() = std::move(lookup.result);
      if (!lookup.value.ParseDetail(include_orbit_, response_->mutable_orbit())) {
        throw std::runtime_error("the orbit of cache entry " + key_ + " does not parse");
      }
      ToProto(resolved_, response_->mutable_model());
      response_->set_cache_key(key_);
      response_->set_cache_hit(lookup.cache_hit);
      log_.set_cache(lookup.cache_hit ? "hit" : lookup.shared ? "shared" : "miss");
      log_.set_detail(std::string("outcome=") +
                      v1::SteadyOutcome_Name(response_->result().outcome()));
      if (response_->result().outcome() == v1::STEADY_OUTCOME_CANCELLED) {
        status = grpc::Status(grpc::StatusCode::CANCELLED, "the steady state was cancelled");
      }
    } catch (...) {
      status = ToGrpcStatus(std::current_exception());
    }
    Complete(std::move(status));
  }

  // The last access to this object: OnDone may delete it as soon as Finish runs.
  void Complete(grpc::Status status) {
    log_.Write(status);
    Finish(std::move(status));
  }

  ServiceContext* const service_;
  v1::SteadyStateResponse* const response_;  // owned by gRPC, alive until OnDone
  RequestLog log_;
  core::CancellationToken cancel_;
  ResolvedInputs resolved_;
  core::SteadyStateOptions options_;
  std::string key_;
  bool include_orbit_ = false;
  TrackedCall tracked_;  // last: its cancel function uses cancel_
};

}  // namespace

grpc::ServerUnaryReactor* StartSteadyStateCall(ServiceContext* service,
                                               const v1::SteadyStateRequest& request,
                                               v1::SteadyStateResponse* response) {
  return new SteadyStateCall(service, request, response);
}

}  // namespace gearrattle::server
