// The one boundary where errors become gRPC statuses.
//
//   core::InvalidInputError      -> INVALID_ARGUMENT, with a google.rpc.Status whose
//                                   details hold a packed google.rpc.BadRequest (one
//                                   FieldViolation per bad field, proto paths; a derived
//                                   quantity leads its description), sent as
//                                   the binary "grpc-status-details-bin" trailer
//   ServiceError(kLimit)         -> RESOURCE_EXHAUSTED (a request over a server limit),
//                                   with the same BadRequest details naming the field
//   ServiceError(kCapacity)      -> RESOURCE_EXHAUSTED (the worker queue is full)
//   ServiceError(kDraining)      -> UNAVAILABLE (the server is shutting down)
//   anything else                -> INTERNAL
//
// Numerical outcomes (not converged, solver failure) are results, not errors, and never
// reach this file.
#pragma once

#include <exception>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <grpcpp/support/status.h>

#include "gearrattle/input_error.h"
#include "src/conversion.h"

namespace gearrattle::server {

class ServiceError : public std::runtime_error {
 public:
  enum class Kind { kLimit, kCapacity, kDraining };
  ServiceError(Kind kind, const std::string& message)
      : std::runtime_error(message), kind_(kind) {}
  // A request over a limit: `violation` names the proto field that asked for too much.
  ServiceError(Kind kind, const std::string& message, ProtoFieldViolation violation)
      : std::runtime_error(message), kind_(kind), violation_(std::move(violation)) {}
  Kind kind() const { return kind_; }
  // Empty field when the error is not about one field (capacity, draining).
  const ProtoFieldViolation& violation() const { return violation_; }

 private:
  Kind kind_;
  ProtoFieldViolation violation_;
};

// The status for the exception in `error`.
grpc::Status ToGrpcStatus(const std::exception_ptr& error);

// RESOURCE_EXHAUSTED for a call the worker pool has no room for.
grpc::Status PoolFullStatus();
// UNAVAILABLE for a call that arrives while the server drains.
grpc::Status DrainingStatus();

// INVALID_ARGUMENT with the BadRequest details described above.
grpc::Status InvalidArgumentStatus(const std::vector<ProtoFieldViolation>& violations);

}  // namespace gearrattle::server
