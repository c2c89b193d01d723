// How the CLI reaches the server: the --server address, the --timeout deadline, and
// the access options (TLS, bearer token) of a server that requires them.
#pragma once

#include <grpcpp/channel.h>
#include <grpcpp/client_context.h>

#include <chrono>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>

namespace CLI {
class App;
}

namespace gearrattle::cli {

// Flags that every command shares (given before or after the command name).
struct GlobalOptions {
  // Any gRPC target: HOST:PORT, dns:///NAME:PORT (every address the name resolves to),
  // ipv4:A:P,B:Q, ipv6:[A]:P,[B]:Q, unix:PATH; or $GEARRATTLE_SERVER.
  std::string server = "127.0.0.1:50051";
  std::optional<double> timeout_s;         // unset: the command's default deadline
  bool tls = false;          // --tls, or implied by --tls-ca
  std::string tls_ca_file;   // PEM roots to trust instead of the system's
  std::string token_file;    // first line: the bearer token; else $GEARRATTLE_TOKEN
};

// Adds --tls, --tls-ca and --token-file to `app` (global flags, like --server).
void AddAccessFlags(CLI::App* app, GlobalOptions* options);

// Unary calls answer within seconds on the paper's cases, so a minute means trouble;
// streams (simulate, sweep) may legitimately run for hours and get no default deadline.
inline constexpr double kDefaultUnaryTimeoutS = 60.0;

// The gRPC target for --server: as given, except that a comma-separated list of IP
// literals without a scheme ("127.0.0.1:5001,127.0.0.1:5002") gets gRPC's ipv4: (or
// ipv6:) scheme, which is how gRPC spells several static addresses.
std::string GrpcTarget(const std::string& server);

// A channel to GrpcTarget(options.server) with the round_robin policy: every call goes to
// the next replica that is up, among all the addresses the target names or resolves to.
// TLS when asked; every call carries "authorization: Bearer <token>" when a token is
// given. Throws UsageError when a --tls-ca or --token-file cannot be read.
std::shared_ptr<grpc::Channel> OpenChannel(const GlobalOptions& options);

// Before calls that should spread over the replicas: round_robin only picks replicas it
// is connected to, so calls made at once on a new channel would all go to the first one
// that connects. Sends health checks (each to the next connected replica) until
// `expected` distinct replicas have answered, or, when `expected` is 0 (a DNS name: the
// count is unknown), until no new one has answered for kReplicaSettle; at most `timeout`
// in all. Returns the number of distinct replicas seen.
inline constexpr std::chrono::milliseconds kReplicaSettle{300};
std::size_t WaitForReplicas(const std::shared_ptr<grpc::Channel>& channel, std::size_t expected,
                            std::chrono::milliseconds timeout);

// The number of addresses of an ipv4:/ipv6: list target (GrpcTarget), else 0 (unknown).
std::size_t StaticAddressCount(const std::string& target);

// Sets the deadline from --timeout, else from `default_timeout_s` (unset: none).
void ApplyDeadline(const GlobalOptions& options, std::optional<double> default_timeout_s,
                   grpc::ClientContext* context);

}  // namespace gearrattle::cli
