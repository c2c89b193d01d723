// The gearrattle CLI's exit codes, one place so --help, docs/cli.md and the code agree.
#pragma once

namespace gearrattle::cli {

enum ExitCode : int {
  kExitSuccess = 0,
  kExitUsage = 2,     // bad flags or a bad input file: nothing was sent, or the file is unusable
  kExitServer = 3,    // the server or the RPC failed (unreachable, INVALID_ARGUMENT, deadline, ...)
  kExitMismatch = 4,  // `check`: a mismatch beyond tolerance, or a case that compared nothing
  kExitOutput = 5,    // the output (stdout, --output, --events, --junit) could not be written in full
};

// Text for `gearrattle --help`.
inline constexpr const char* kExitCodeHelp =
    "Exit codes:\n"
    "  0  success\n"
    "  2  usage error (bad flag, value out of range, unreadable reference file)\n"
    "  3  server or RPC error (unreachable, rejected input, deadline, solver failure;\n"
    "     sweep: a point rejected, solver_failure or cancelled)\n"
    "  4  check: a result differs from the reference beyond its tolerance, or a case\n"
    "     compared no field\n"
    "  5  local output error: stdout, --output, --events or --junit could not be written\n"
    "     in full (disk full, I/O error); takes precedence over 3 and 4\n";

}  // namespace gearrattle::cli
