// How the CLI reaches the server: the --server address and the --timeout deadline.
#pragma once

#include <grpcpp/channel.h>
#include <grpcpp/client_context.h>

#include <memory>
#include <optional>
#include <string>

namespace gearrattle::cli {

// Flags that every command shares (given before or after the command name).
struct GlobalOptions {
  std::string server = "127.0.0.1:50051";  // or $GEARRATTLE_SERVER
  std::optional<double> timeout_s;         // unset: the command's default deadline
};

// Unary calls answer within seconds on the paper's cases, so a minute means trouble;
// streams (simulate, sweep) may legitimately run for hours and get no default deadline.
inline constexpr double kDefaultUnaryTimeoutS = 60.0;

std::shared_ptr<grpc::Channel> OpenChannel(const GlobalOptions& options);

// Sets the deadline from --timeout, else from `default_timeout_s` (unset: none).
void ApplyDeadline(const GlobalOptions& options, std::optional<double> default_timeout_s,
                   grpc::ClientContext* context);

}  // namespace gearrattle::cli
