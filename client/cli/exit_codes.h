// The gearrattle CLI's exit codes, one place so --help, docs/cli.md and the code agree.
#pragma once

namespace gearrattle::cli {

enum ExitCode : int {
  kExitSuccess = 0,
  kExitUsage = 2,     // bad flags or a bad input file: nothing was sent, or the file is unusable
  kExitServer = 3,    // the server or the RPC failed (unreachable, INVALID_ARGUMENT, deadline, ...)
  kExitMismatch = 4,  // `check`: a result differs from its reference beyond tolerance
};

// Text for `gearrattle --help`.
inline constexpr const char* kExitCodeHelp =
    "Exit codes:\n"
    "  0  success\n"
    "  2  usage error (bad flag, value out of range, unreadable reference file)\n"
    "  3  server or RPC error (unreachable, rejected input, deadline, solver failure)\n"
    "  4  check: a result differs from the reference beyond its tolerance\n";

}  // namespace gearrattle::cli
