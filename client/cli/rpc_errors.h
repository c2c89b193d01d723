// Turning a failed RPC into a message a person can act on: the status code's name, the
// server's message and, for INVALID_ARGUMENT, each google.rpc.BadRequest field violation
// carried in the rich status details (grpc-status-details-bin).
#pragma once

#include <grpcpp/support/status.h>

#include <string>

#include "support/status_code_name.h"

namespace gearrattle::cli {

// "INVALID_ARGUMENT", "UNAVAILABLE", ... (shared with the server's request log).
using rpc::StatusCodeName;

// One line: "<CODE>: <message>", or with BadRequest details
// "<CODE>: --flag (field) <description>; ..." (the flag when one sets the field).
std::string DescribeRpcStatus(const grpc::Status& status);

}  // namespace gearrattle::cli
