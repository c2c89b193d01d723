// `gearrattle health`: grpc.health.v1 Check. Exit 0 only when the answer is SERVING, so
// that scripts and probes can wait on it.
#include <iostream>
#include <memory>

#include "../exit_codes.h"
#include "../rpc_errors.h"
#include "command.h"
#include "grpc/health/v1/health.grpc.pb.h"

namespace gearrattle::cli {
namespace {

int RunHealth(const std::string& service, const GlobalOptions& global) {
  auto stub = grpc::health::v1::Health::NewStub(OpenChannel(global));
  grpc::ClientContext context;
  ApplyDeadline(global, kDefaultUnaryTimeoutS, &context);
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(service);
  grpc::health::v1::HealthCheckResponse response;
  const grpc::Status status = stub->Check(&context, request, &response);
  if (!status.ok()) {
    // grpc-health-probe style: a status word on stdout even when there is no answer.
    std::cout << (status.error_code() == grpc::StatusCode::UNAVAILABLE
                      ? std::string("UNREACHABLE")
                      : StatusCodeName(status.error_code()))
              << '\n';
    std::cerr << "error: health check on " << global.server
              << " failed: " << DescribeRpcStatus(status) << '\n';
    return kExitServer;
  }
  std::cout << grpc::health::v1::HealthCheckResponse::ServingStatus_Name(response.status()) << '\n';
  return response.status() == grpc::health::v1::HealthCheckResponse::SERVING ? kExitSuccess
                                                                             : kExitServer;
}

}  // namespace

Command AddHealthCommand(CLI::App* app, const GlobalOptions* global) {
  auto service = std::make_shared<std::string>();
  CLI::App* command = app->add_subcommand(
      "health", "grpc.health.v1 Check: prints SERVING, NOT_SERVING, ...; exit 0 when SERVING");
  command->add_option("--service", *service,
                      "service to ask about (default \"\": the whole server), e.g. "
                      "gearrattle.v1.GearRattle");
  return {command, [service, global] { return RunHealth(*service, *global); }};
}

}  // namespace gearrattle::cli
