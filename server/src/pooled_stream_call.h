// The shape of a server-streaming call computed on one pool thread (Simulate, Continue,
// Bifurcation): admitted by the call tracker, the request prepared on the gRPC thread
// (conversion, validation, limits: cheap), the computation queued on the pool, where it
// writes its messages with back-pressure (StreamWriter), then the status logged and the
// call finished once the queued messages are out. Sweep, whose work is shared among
// several workers, has its own (sweep_executor.h).
#pragma once

#include <exception>
#include <functional>
#include <string_view>
#include <utility>

#include "src/request_log.h"
#include "src/service_context.h"
#include "src/status.h"
#include "src/stream_writer.h"

namespace gearrattle::server {

template <typename Message>
class PooledStreamCall : public StreamWriter<Message> {
 protected:
  PooledStreamCall(ServiceContext* service, std::string_view method, std::size_t queued)
      : StreamWriter<Message>(&service->tracker, queued), service_(service),
        log_(method, service->metrics) {}

  // The last statement of the derived constructor: runs `prepare` here (an exception
  // finishes the call with its status), then queues Compute() on the pool.
  void Start(const std::function<void()>& prepare) {
    if (!this->admitted()) {
      Complete(DrainingStatus());
      return;
    }
    try {
      prepare();
    } catch (...) {
      Complete(ToGrpcStatus(std::current_exception()));
      return;
    }
    if (!service_->pool.TrySubmit([this] { Run(); })) Complete(PoolFullStatus());
  }

  // On a pool thread: writes the messages (Write() returns false once the call is
  // cancelled or broken) and returns the status to finish with.
  virtual grpc::Status Compute() = 0;

  ServiceContext* service() const { return service_; }
  RequestLog& log() { return log_; }

 private:
  void Run() {
    grpc::Status status;
    try {
      status = Compute();
    } catch (...) {
      status = ToGrpcStatus(std::current_exception());
    }
    Complete(std::move(status));
  }

  // The last access to this object: it may be deleted as soon as Finish runs.
  void Complete(grpc::Status status) {
    log_.Write(status);
    this->FinishWhenWritten(std::move(status));
  }

  ServiceContext* const service_;
  RequestLog log_;
};

}  // namespace gearrattle::server
