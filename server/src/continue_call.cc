// Continue: a branch of periodic orbits traced by pseudo-arclength continuation and
// streamed point by point (the model at the start first, the summary last), computed on
// one pool thread. Writes block while the client is behind, so a slow client slows the
// branch down; cancellation (client, deadline, shutdown) ends it between map
// evaluations. Branches are not cached: each point costs less than a cache lookup would
// save, and a branch is rarely asked for twice.
#include <exception>
#include <string>
#include <utility>

#include "gearrattle/continuation.h"
#include "src/calls.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/pooled_stream_call.h"

namespace gearrattle::server {
namespace {

// Branch points are small (about 300 bytes): a few queued keep the stream busy.
constexpr std::size_t kQueuedMessages = 8;

class ContinueCall final : public PooledStreamCall<v1::ContinueResponse> {
 public:
  ContinueCall(ServiceContext* service, const v1::ContinueRequest& request)
      : PooledStreamCall(service, "Continue", kQueuedMessages) {
    Start([&] { Prepare(request); });
  }

 private:
  void Prepare(const v1::ContinueRequest& request) {
    const ModelInputs base = FromProto(request.model());
    spec_ = ToContinuationSpec(request, base);
    core::ViolationCollector violations;
    spec_.CheckInto(&violations);
    violations.ThrowIfAny();
    // The model at the start: resolved here so that a bad model is INVALID_ARGUMENT now.
    start_.inputs = base;
    core::ModelInputSpecs specs{base.gear_pair, base.loading, base.initial_state};
    core::ApplySweepValue(spec_.parameter, spec_.start, &specs);
    start_.inputs.gear_pair = specs.gear_pair;
    start_.inputs.loading = specs.loading;
    start_.resolved = core::ResolveModel(specs.gear_pair, specs.loading, base.damping_law);
    CheckContinuationLimits(spec_, service()->limits);
  }

  grpc::Status Compute() override {
    v1::ContinueResponse header;
    ToProto(start_, header.mutable_model());
    if (!Write(std::move(header))) return Cancelled();
    const core::ContinuationSummary summary =
        core::Continue(spec_, &cancel_token(), [this](const core::BranchPoint& point) {
          v1::ContinueResponse message;
          ToProto(point, message.mutable_point());
          // A failed write cancelled the token: the branch stops at its next poll.
          Write(std::move(message));
        });
    if (cancelled() || summary.end == core::BranchEnd::kCancelled) return Cancelled();
    log().set_detail("points=" + std::to_string(summary.points) + " end=" +
                    std::string(core::ToString(summary.end)));
    v1::ContinueResponse last;
    ToProto(summary, last.mutable_summary());
    if (!Write(std::move(last))) return Cancelled();
    return grpc::Status::OK;
  }

  static grpc::Status Cancelled() {
    return grpc::Status(grpc::StatusCode::CANCELLED, "the continuation was cancelled");
  }

  core::ContinuationSpec spec_;
  ResolvedInputs start_;
};

}  // namespace

grpc::ServerWriteReactor<v1::ContinueResponse>* StartContinueCall(
    ServiceContext* service, const v1::ContinueRequest& request) {
  if (request.has_system() || request.has_driveline()) return StartSystemContinueCall(service, request);
  return new ContinueCall(service, request);
}

}  // namespace gearrattle::server
