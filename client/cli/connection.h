// How the CLI reaches the server: the --server address, the --timeout deadline, and
// the access options (TLS, bearer token) of a server that requires them.
#pragma once

#include <grpcpp/channel.h>
#include <grpcpp/client_context.h>

#include <memory>
#include <optional>
#include <string>

namespace CLI {
class App;
}

namespace gearrattle::cli {

// Flags that every command shares (given before or after the command name).
struct GlobalOptions {
  std::string server = "127.0.0.1:50051";  // or $GEARRATTLE_SERVER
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

// TLS when asked; every call carries "authorization: Bearer <token>" when a token is
// given. Throws UsageError when a --tls-ca or --token-file cannot be read.
std::shared_ptr<grpc::Channel> OpenChannel(const GlobalOptions& options);

// Sets the deadline from --timeout, else from `default_timeout_s` (unset: none).
void ApplyDeadline(const GlobalOptions& options, std::optional<double> default_timeout_s,
                   grpc::ClientContext* context);

}  // namespace gearrattle::cli
