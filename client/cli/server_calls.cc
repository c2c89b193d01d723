#include "server_calls.h"

#include <iostream>

#include "errors.h"
#include "params_json.h"
#include "rpc_errors.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;

namespace {

// One unary call with the CLI's unary deadline; `name` is the method's, for the error.
template <typename Request, typename Response>
Response CallUnary(grpc::Status (v1::GearRattle::Stub::*method)(grpc::ClientContext*,
                                                                  const Request&, Response*),
                   v1::GearRattle::Stub& stub, const GlobalOptions& global,
                   const Request& request, const char* name) {
  grpc::ClientContext context;
  ApplyDeadline(global, kDefaultUnaryTimeoutS, &context);
  Response response;
  const grpc::Status status = (stub.*method)(&context, request, &response);
  if (!status.ok()) throw RpcFailure(std::string(name) + " on " + global.server, status);
  return response;
}

}  // namespace

v1::SteadyStateResponse CallSteadyState(v1::GearRattle::Stub& stub, const GlobalOptions& global,
                                        const v1::ModelSpec& model,
                                        const v1::SteadyOptions& options) {
  v1::SteadyStateRequest request;
  *request.mutable_model() = model;
  *request.mutable_options() = options;
  return CallUnary(&v1::GearRattle::Stub::SteadyState, stub, global, request, "SteadyState");
}

v1::SteadyStateResponse CallSystemSteadyState(v1::GearRattle::Stub& stub,
                                              const GlobalOptions& global,
                                              const v1::SystemSpec& system,
                                              const v1::SteadyOptions& options) {
  v1::SteadyStateRequest request;
  *request.mutable_system() = system;
  *request.mutable_options() = options;
  return CallUnary(&v1::GearRattle::Stub::SteadyState, stub, global, request, "SteadyState");
}

v1::SteadyStateResponse CallSteadyStateRequest(v1::GearRattle::Stub& stub,
                                               const GlobalOptions& global,
                                               const v1::SteadyStateRequest& request) {
  return CallUnary(&v1::GearRattle::Stub::SteadyState, stub, global, request, "SteadyState");
}

v1::DescribeResponse CallDescribe(v1::GearRattle::Stub& stub, const GlobalOptions& global) {
  return CallUnary(&v1::GearRattle::Stub::Describe, stub, global, v1::DescribeRequest(),
                   "Describe");
}

v1::SteadyStateResponse CallPeriodicOrbit(v1::GearRattle::Stub& stub, const GlobalOptions& global,
                                          const v1::PeriodicOrbitRequest& request) {
  return CallUnary(&v1::GearRattle::Stub::PeriodicOrbit, stub, global, request, "PeriodicOrbit");
}

v1::LyapunovResponse CallLyapunov(v1::GearRattle::Stub& stub, const GlobalOptions& global,
                                  const v1::LyapunovRequest& request) {
  return CallUnary(&v1::GearRattle::Stub::Lyapunov, stub, global, request, "Lyapunov");
}

std::optional<v1::DescribeResponse> FetchDescribe(v1::GearRattle::Stub& stub,
                                                  const GlobalOptions& global,
                                                  const std::string& without) {
  try {
    return CallDescribe(stub, global);
  } catch (const RpcFailure& failure) {
    std::cerr << "warning: " << failure.what() << " failed: "
              << DescribeRpcStatus(failure.status()) << "; " << without << '\n';
    return std::nullopt;
  }
}

std::optional<v1::DescribeResponse> FetchServerDefaults(v1::GearRattle::Stub& stub,
                                                       const GlobalOptions& global) {
  return FetchDescribe(stub, global, kParamsWithoutDefaults);
}

Json FullParams(const std::optional<v1::DescribeResponse>& defaults, const v1::ModelSpec& request,
                const v1::SteadyOptions& options) {
  return ParamsJsonFromSpec(defaults ? MergeOverDefaults(*defaults, request) : request, options);
}

}  // namespace gearrattle::cli
