#include "connection.h"

#include <grpcpp/create_channel.h>
#include <grpcpp/security/credentials.h>
#include <grpcpp/support/channel_arguments.h>

#include <algorithm>
#include <chrono>
#include <set>
#include <string_view>
#include <thread>

#include "grpc/health/v1/health.grpc.pb.h"

namespace gearrattle::cli {

namespace {

// The JSON service config that selects round_robin (gRPC's service config format,
// doc/service_config.md); used unless the name resolver supplies a config of its own.
constexpr const char* kRoundRobinServiceConfig =
    R"({"loadBalancingConfig": [{"round_robin": {}}]})";

bool IsIpv4Address(std::string_view address) {  // "a.b.c.d:port"
  const std::size_t colon = address.rfind(':');
  if (colon == std::string_view::npos || colon + 1 == address.size()) return false;
  const std::string_view host = address.substr(0, colon);
  return !host.empty() && host.find_first_not_of("0123456789.") == std::string_view::npos &&
         address.substr(colon + 1).find_first_not_of("0123456789") == std::string_view::npos;
}

bool IsIpv6Address(std::string_view address) {  // "[v6]:port"
  const std::size_t close = address.find("]:");
  return address.starts_with('[') && close != std::string_view::npos &&
         close + 2 < address.size();
}

}  // namespace

std::string GrpcTarget(const std::string& server) {
  if (server.find(',') == std::string::npos) return server;
  bool all_v4 = true;
  bool all_v6 = true;
  std::string_view rest = server;
  while (true) {
    const std::size_t comma = rest.find(',');
    const std::string_view address = rest.substr(0, comma);
    all_v4 = all_v4 && IsIpv4Address(address);
    all_v6 = all_v6 && IsIpv6Address(address);
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  if (all_v4) return "ipv4:" + server;
  if (all_v6) return "ipv6:" + server;
  return server;  // a scheme of its own, or something gRPC will reject with its reason
}

std::shared_ptr<grpc::Channel> OpenChannel(const GlobalOptions& options) {
  grpc::ChannelArguments arguments;
  arguments.SetServiceConfigJSON(kRoundRobinServiceConfig);
  // Chunks are far below 4 MiB, but a steady state with its orbit or a describe of a
  // future server may not be; the client has no reason to refuse a large answer.
  arguments.SetMaxReceiveMessageSize(-1);
  return grpc::CreateCustomChannel(GrpcTarget(options.server), grpc::InsecureChannelCredentials(),
                                   arguments);
}

std::size_t StaticAddressCount(const std::string& target) {
  if (!target.starts_with("ipv4:") && !target.starts_with("ipv6:")) return 0;
  return static_cast<std::size_t>(std::count(target.begin(), target.end(), ',')) + 1;
}

std::size_t WaitForReplicas(const std::shared_ptr<grpc::Channel>& channel, std::size_t expected,
                            std::chrono::milliseconds timeout) {
  using Clock = std::chrono::steady_clock;
  constexpr auto kCheckTimeout = std::chrono::milliseconds(500);
  constexpr auto kRetryPause = std::chrono::milliseconds(20);
  const auto give_up = Clock::now() + timeout;
  auto last_new = Clock::now();
  std::set<std::string> seen;
  auto stub = grpc::health::v1::Health::NewStub(channel);
  while (Clock::now() < give_up) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + kCheckTimeout);
    grpc::health::v1::HealthCheckResponse response;
    const grpc::Status status =
        stub->Check(&context, grpc::health::v1::HealthCheckRequest(), &response);
    if (status.ok() && seen.insert(context.peer()).second) last_new = Clock::now();
    if (expected > 0 ? seen.size() >= expected
                     : !seen.empty() && Clock::now() - last_new >= kReplicaSettle) {
      break;
    }
    if (!status.ok()) std::this_thread::sleep_for(kRetryPause);
  }
  return seen.size();
}
void ApplyDeadline(const GlobalOptions& options, std::optional<double> default_timeout_s,
                   grpc::ClientContext* context) {
  const std::optional<double> timeout_s = options.timeout_s ? options.timeout_s : default_timeout_s;
  if (!timeout_s) return;
  const auto timeout = std::chrono::duration_cast<std::chrono::system_clock::duration>(
      std::chrono::duration<double>(*timeout_s));
  context->set_deadline(std::chrono::system_clock::now() + timeout);
}

}  // namespace gearrattle::cli
