// The ways a command fails, each mapped to one exit code in main.cc: a UsageError
// (exit 2) before anything is sent, an RpcFailure (exit 3) when the server says no, an
// OutputError (exit 5) when the results could not be written out in full.
#pragma once

#include <grpcpp/support/status.h>

#include <stdexcept>
#include <string>
#include <utility>

namespace gearrattle::cli {

// Bad flags, values or input files. The message names the field, the value and what is
// allowed, so that the user can fix the command line without reading the docs.
class UsageError : public std::runtime_error {
 public:
  explicit UsageError(const std::string& message) : std::runtime_error(message) {}
};

// A failed RPC (or a run the server could not complete). `what` says which call failed;
// the status carries the server's code, message and rich details.
class RpcFailure : public std::runtime_error {
 public:
  RpcFailure(const std::string& what, grpc::Status status)
      : std::runtime_error(what), status_(std::move(status)) {}
  const grpc::Status& status() const { return status_; }

 private:
  grpc::Status status_;
};

// Writing stdout, --output or --events failed (disk full, /dev/full, I/O error): the
// output is incomplete, whatever the server answered. The message says which output.
class OutputError : public std::runtime_error {
 public:
  explicit OutputError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace gearrattle::cli
