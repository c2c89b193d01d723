#include "pinned_request.h"

#include "params_json.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

// `given` over `defaults`: set fields win (protobuf's merge).
template <typename Message>
Message Merged(const Message& defaults, const Message& given) {
  Message merged = defaults;
  merged.MergeFrom(given);
  return merged;
}

// A coupled system and a driveline have no server defaults: their files are complete as
// given (and writing the model in would replace them in the request's oneof).
template <typename Request>
void MergeModel(const v1::DescribeResponse& d, Request* request) {
  if (request->has_system()) return;
  if constexpr (requires { request->has_driveline(); }) {
    if (request->has_driveline()) return;
  }
  *request->mutable_model() = MergeOverDefaults(d, request->model());
}

}  // namespace

v1::SteadyStateRequest WithServerDefaults(const v1::DescribeResponse& d,
                                          v1::SteadyStateRequest request) {
  MergeModel(d, &request);
  return request;
}

v1::PeriodicOrbitRequest WithServerDefaults(const v1::DescribeResponse& d,
                                            v1::PeriodicOrbitRequest request) {
  MergeModel(d, &request);
  *request.mutable_options() = Merged(d.shooting_defaults(), request.options());
  return request;
}

v1::ContinueRequest WithServerDefaults(const v1::DescribeResponse& d, v1::ContinueRequest request) {
  MergeModel(d, &request);
  *request.mutable_continuation() = Merged(d.continuation_defaults(), request.continuation());
  return request;
}

v1::LyapunovRequest WithServerDefaults(const v1::DescribeResponse& d, v1::LyapunovRequest request) {
  MergeModel(d, &request);
  *request.mutable_options() = Merged(d.lyapunov_defaults(), request.options());
  return request;
}

v1::BifurcationRequest WithServerDefaults(const v1::DescribeResponse& d,
                                          v1::BifurcationRequest request) {
  MergeModel(d, &request);
  *request.mutable_options() = Merged(d.diagram_defaults(), request.options());
  return request;
}

template <typename Request>
Json PinnedParams(const std::optional<v1::DescribeResponse>& describe, const Request& request) {
  return RequestParamsJson(describe ? WithServerDefaults(*describe, request) : request);
}

template Json PinnedParams(const std::optional<v1::DescribeResponse>&,
                           const v1::SteadyStateRequest&);
template Json PinnedParams(const std::optional<v1::DescribeResponse>&,
                           const v1::PeriodicOrbitRequest&);
template Json PinnedParams(const std::optional<v1::DescribeResponse>&, const v1::ContinueRequest&);
template Json PinnedParams(const std::optional<v1::DescribeResponse>&, const v1::LyapunovRequest&);
template Json PinnedParams(const std::optional<v1::DescribeResponse>&,
                           const v1::BifurcationRequest&);

}  // namespace gearrattle::cli
