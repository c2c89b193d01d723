// Names of gRPC status codes, shared by the server's request log and the CLI's messages
// (hand-written support code shipped with the generated protocol library).
#pragma once

#include <grpcpp/support/status.h>

#include <string>

namespace gearrattle::rpc {

// "INVALID_ARGUMENT", ...; "STATUS_<n>" for a code gRPC does not define.
std::string StatusCodeName(grpc::StatusCode code);

}  // namespace gearrattle::rpc
