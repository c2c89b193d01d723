// Output that could not be written is an error, never a silent loss: `simulate -o
// /dev/full` or `sweep > full-disk/file` must not exit 0 with the results gone. Every
// command checks its streams after each flush and at the end; a failure throws an
// OutputError (exit 5) that names the output and, when the system said, why.
#pragma once

#include <fstream>
#include <ostream>
#include <string>

namespace gearrattle::cli {

// Flushes `out` and throws OutputError("writing <what> failed: <reason>; ...") when the
// flush or any earlier write failed. `what`: "stdout", "--output 'run.csv'", ...
void RequireWritten(std::ostream& out, const std::string& what);

// Flushes and closes `file` (closing can fail too, e.g. on NFS), then as RequireWritten.
void CloseWritten(std::ofstream& file, const std::string& what);

}  // namespace gearrattle::cli
