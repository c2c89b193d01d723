#include "server_calls.h"

#include <iostream>

#include "errors.h"
#include "params_json.h"
#include "rpc_errors.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;

v1::SteadyStateResponse CallSteadyState(v1::GearRattle::Stub& stub, const GlobalOptions& global,
                                        const v1::ModelSpec& model,
                                        const v1::SteadyOptions& options) {
  v1::SteadyStateRequest request;
  *request.mutable_model() = model;
  *request.mutable_options() = options;
  grpc::ClientContext context;
  ApplyDeadline(global, kDefaultUnaryTimeoutS, &context);
  v1::SteadyStateResponse response;
  const grpc::Status status = stub.SteadyState(&context, request, &response);
  if (!status.ok()) throw RpcFailure("SteadyState on " + global.server, status);
  return response;
}

v1::DescribeResponse CallDescribe(v1::GearRattle::Stub& stub, const GlobalOptions& global) {
  grpc::ClientContext context;
  ApplyDeadline(global, kDefaultUnaryTimeoutS, &context);
  v1::DescribeResponse response;
  const grpc::Status status = stub.Describe(&context, v1::DescribeRequest(), &response);
  if (!status.ok()) throw RpcFailure("Describe on " + global.server, status);
  return response;
}

std::optional<v1::DescribeResponse> FetchServerDefaults(v1::GearRattle::Stub& stub,
                                                       const GlobalOptions& global) {
  try {
    return CallDescribe(stub, global);
  } catch (const RpcFailure& failure) {
    std::cerr << "warning: could not read the server's defaults (" << failure.what() << ": "
              << DescribeRpcStatus(failure.status())
              << "); \"params\" lists only the inputs given explicitly\n";
    return std::nullopt;
  }
}

Json FullParams(const std::optional<v1::DescribeResponse>& defaults, const v1::ModelSpec& request,
                const v1::SteadyOptions& options) {
  return ParamsJsonFromSpec(defaults ? MergeOverDefaults(*defaults, request) : request, options);
}

}  // namespace gearrattle::cli
