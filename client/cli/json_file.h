// Reading a JSON input file (--file, --system): one place for the two errors a user sees.
#pragma once

#include <string>

#include "cli_json.h"

namespace gearrattle::cli {

// Throws UsageError "<flag> <path>: cannot be read" or "...: not valid JSON".
Json ReadJsonFile(const std::string& path, const std::string& flag);

}  // namespace gearrattle::cli
