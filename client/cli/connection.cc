#include "connection.h"

#include <CLI/CLI.hpp>
#include <grpcpp/create_channel.h>
#include <grpcpp/security/credentials.h>
#include <grpcpp/support/channel_arguments.h>
#include <grpcpp/support/client_interceptor.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "errors.h"
#include "grpc/health/v1/health.grpc.pb.h"

namespace gearrattle::cli {
namespace {

std::string ReadFileOrThrow(const std::string& path, const std::string& flag) {
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) throw UsageError(flag + " = " + path + ": cannot open the file");
  std::ostringstream content;
  content << in.rdbuf();
  return content.str();
}

// The token, from --token-file (its first line) or $GEARRATTLE_TOKEN; empty: none.
std::string Token(const GlobalOptions& options) {
  std::string text;
  if (!options.token_file.empty()) {
    text = ReadFileOrThrow(options.token_file, "--token-file");
    text = text.substr(0, text.find('\n'));
  } else if (const char* variable = std::getenv("GEARRATTLE_TOKEN"); variable != nullptr) {
    text = variable;
  }
  const std::size_t begin = text.find_first_not_of(" \t\r");
  if (begin == std::string::npos) {
    if (!options.token_file.empty()) throw UsageError("--token-file holds no token");
    return {};
  }
  return text.substr(begin, text.find_last_not_of(" \t\r") - begin + 1);
}

// Adds the bearer token to every call's metadata. Call credentials would do the same
// but gRPC sends them only over TLS, and a token may also guard a plaintext loopback.
class BearerToken final : public grpc::experimental::Interceptor {
 public:
  explicit BearerToken(const std::string* header) : header_(header) {}
  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(
            grpc::experimental::InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      methods->GetSendInitialMetadata()->emplace("authorization", *header_);
    }
    methods->Proceed();
  }

 private:
  const std::string* header_;
};

class BearerTokenFactory final : public grpc::experimental::ClientInterceptorFactoryInterface {
 public:
  explicit BearerTokenFactory(const std::string& token) : header_("Bearer " + token) {}
  grpc::experimental::Interceptor* CreateClientInterceptor(
      grpc::experimental::ClientRpcInfo* /*info*/) override {
    return new BearerToken(&header_);
  }

 private:
  const std::string header_;
};

}  // namespace

void AddAccessFlags(CLI::App* app, GlobalOptions* options) {
  app->add_flag("--tls", options->tls, "connect with TLS, trusting the system's roots");
  app->add_option("--tls-ca", options->tls_ca_file,
                  "connect with TLS, trusting the PEM roots in this file")
      ->envname("GEARRATTLE_TLS_CA")
      ->type_name("FILE");
  app->add_option("--token-file", options->token_file,
                  "send the bearer token on this file's first line (default: $GEARRATTLE_TOKEN)")
      ->type_name("FILE");
}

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
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (options.tls || !options.tls_ca_file.empty()) {
    grpc::SslCredentialsOptions ssl;
    if (!options.tls_ca_file.empty()) {
      ssl.pem_root_certs = ReadFileOrThrow(options.tls_ca_file, "--tls-ca");
    }
    credentials = grpc::SslCredentials(ssl);
  }
  const std::string token = Token(options);
  const std::string target = GrpcTarget(options.server);
  if (token.empty()) return grpc::CreateCustomChannel(target, credentials, arguments);
  std::vector<std::unique_ptr<grpc::experimental::ClientInterceptorFactoryInterface>> hooks;
  hooks.push_back(std::make_unique<BearerTokenFactory>(token));
  return grpc::experimental::CreateCustomChannelWithInterceptors(target, credentials,
                                                                 arguments, std::move(hooks));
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
