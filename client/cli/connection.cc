#include "connection.h"

#include <grpcpp/create_channel.h>
#include <grpcpp/security/credentials.h>
#include <grpcpp/support/channel_arguments.h>

#include <chrono>

namespace gearrattle::cli {

std::shared_ptr<grpc::Channel> OpenChannel(const GlobalOptions& options) {
  grpc::ChannelArguments arguments;
  // Chunks are far below 4 MiB, but a steady state with its orbit or a describe of a
  // future server may not be; the client has no reason to refuse a large answer.
  arguments.SetMaxReceiveMessageSize(-1);
  return grpc::CreateCustomChannel(options.server, grpc::InsecureChannelCredentials(), arguments);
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
