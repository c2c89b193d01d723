#include "src/pooled_unary_call.h"

#include <exception>
#include <utility>

#include "src/status.h"

namespace gearrattle::server {

PooledUnaryCall::PooledUnaryCall(ServiceContext* service, std::string_view method)
    : service_(service), log_(method, service->metrics),
      tracked_(&service->tracker, [this] { cancel_.Cancel(); }) {}

void PooledUnaryCall::Start(const std::function<void()>& prepare) {
  if (!tracked_.admitted()) {
    Complete(DrainingStatus());
    return;
  }
  std::optional<grpc::Status> answered;
  try {
    prepare();
    answered = AnswerWithoutPool();
  } catch (...) {
    Complete(ToGrpcStatus(std::current_exception()));
    return;
  }
  if (answered) {
    Complete(std::move(*answered));
    return;
  }
  if (!service_->pool.TrySubmit([this] { Run(); })) Complete(PoolFullStatus());
}

void PooledUnaryCall::Run() {
  grpc::Status status;
  try {
    status = Compute();
  } catch (...) {
    status = ToGrpcStatus(std::current_exception());
  }
  Complete(std::move(status));
}

void PooledUnaryCall::Complete(grpc::Status status) {
  log_.Write(status);
  Finish(std::move(status));
}

}  // namespace gearrattle::server
