// Continue for a coupled system (the request's `system`): its branch streamed point by
// point (no model header; each point's orbit in `system_orbit`), the summary last, on one
// pool thread as the gear pair's. Not cached, for the gear pair's reasons.
#include <string>
#include <utility>

#include "gearrattle/system.h"
#include "gearrattle/system_continuation.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/pooled_stream_call.h"

namespace gearrattle::server {
namespace {

// A system's branch point carries its coordinates and clearances: a few kB for large N.
constexpr std::size_t kQueuedMessages = 8;

class SystemContinueCall final : public PooledStreamCall<v1::ContinueResponse> {
 public:
  SystemContinueCall(ServiceContext* service, const v1::ContinueRequest& request)
      : PooledStreamCall(service, "Continue", kQueuedMessages) {
    Start([&] {
      spec_ = ToSystemContinuationSpec(WithResolvedSystem(request, this->service()->limits.system));
      core::ValidateSystem(spec_.system, this->service()->limits.system);
      core::ValidateSystemContinuation(spec_);  // the system at both ends valid too
      CheckSystemContinuationLimits(spec_, this->service()->limits);
    });
  }

 private:
  grpc::Status Compute() override {
    const core::ContinuationSummary summary = core::ContinueSystem(
        spec_, &cancel_token(), [this](const core::SystemBranchPoint& point) {
          v1::ContinueResponse message;
          ToProto(point, message.mutable_point());
          Write(std::move(message));  // a failed write cancels the token
        });
    if (cancelled() || summary.end == core::BranchEnd::kCancelled) {
      return grpc::Status(grpc::StatusCode::CANCELLED, "the continuation was cancelled");
    }
    log().set_detail("system points=" + std::to_string(summary.points) + " end=" +
                     std::string(core::ToString(summary.end)));
    v1::ContinueResponse last;
    ToProto(summary, last.mutable_summary());
    if (!Write(std::move(last))) {
      return grpc::Status(grpc::StatusCode::CANCELLED, "the continuation was cancelled");
    }
    return grpc::Status::OK;
  }

  core::SystemContinuationSpec spec_;
};

}  // namespace

grpc::ServerWriteReactor<v1::ContinueResponse>* StartSystemContinueCall(
    ServiceContext* service, const v1::ContinueRequest& request) {
  return new SystemContinueCall(service, request);
}

}  // namespace gearrattle::server
