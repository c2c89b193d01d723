#include "output_stream.h"

#include <cerrno>
#include <cstring>

#include "errors.h"

namespace gearrattle::cli {
namespace {

[[noreturn]] void ThrowOutputError(const std::string& what, int error_number) {
  std::string message = "writing " + what + " failed";
  if (error_number != 0) message += std::string(": ") + std::strerror(error_number);
  throw OutputError(message + "; the output is incomplete");
}

}  // namespace

void RequireWritten(std::ostream& out, const std::string& what) {
  // A stream that is already bad failed in an earlier write: errno is that write's, as
  // nothing else ran on this thread since (the checks follow every write batch).
  if (!out) ThrowOutputError(what, errno);
  errno = 0;
  out.flush();
  if (!out) ThrowOutputError(what, errno);
}

void CloseWritten(std::ofstream& file, const std::string& what) {
  RequireWritten(file, what);
  errno = 0;
  file.close();
  if (!file) ThrowOutputError(what, errno);
}

}  // namespace gearrattle::cli
