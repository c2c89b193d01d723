// The shape of every unary call that computes: admitted by the call tracker, the request
// converted, validated and held to the limits on the gRPC thread (cheap), the
// computation queued on the worker pool, the status logged and the call finished. A
// call derives from it, does its preparation in its constructor through Start(), and
// computes in Compute().
#pragma once

#include <functional>
#include <optional>
#include <string_view>

#include <grpcpp/grpcpp.h>

#include "gearrattle/cancellation.h"
#include "src/call_tracker.h"
#include "src/request_log.h"
#include "src/service_context.h"

namespace gearrattle::server {

class PooledUnaryCall : public grpc::ServerUnaryReactor {
 public:
  // Deadline or client cancel: the computation polls the token.
  void OnCancel() override { cancel_.Cancel(); }
  void OnDone() override {
    tracked_.Release();  // before destruction starts: see TrackedCall
    delete this;
  }

 protected:
  PooledUnaryCall(ServiceContext* service, std::string_view method);
  ~PooledUnaryCall() override = default;

  // The last statement of the derived constructor: runs `prepare` here (an exception
  // finishes the call with its status: INVALID_ARGUMENT, RESOURCE_EXHAUSTED, ...), then
  // queues Compute() on the pool (RESOURCE_EXHAUSTED when it is full).
  void Start(const std::function<void()>& prepare);

  // On a pool thread: fills the response and returns the status to finish with; an
  // exception finishes with its status.
  virtual grpc::Status Compute() = 0;
  // On the gRPC thread, after the preparation: the status to finish with when the call
  // can be answered at once without the pool (a result the cache holds in memory: a
  // lookup of microseconds, which the hop to a worker and back would double), nullopt to
  // queue Compute(). An exception finishes with its status.
  virtual std::optional<grpc::Status> AnswerWithoutPool() { return std::nullopt; }

  ServiceContext* service() const { return service_; }
  RequestLog& log() { return log_; }
  const core::CancellationToken* cancel_token() const { return &cancel_; }

 private:
  void Run();
  // The last access to this object: OnDone may delete it as soon as Finish runs.
  void Complete(grpc::Status status);

  ServiceContext* const service_;
  RequestLog log_;
  core::CancellationToken cancel_;
  TrackedCall tracked_;  // last: its cancel function uses cancel_
};

}  // namespace gearrattle::server
