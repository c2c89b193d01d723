// The driveline file of `driveline --file`, `continue|lyapunov|bifurcation --driveline`
// (docs/drivelines.md, examples/drivelines/): the API's DrivelineSpec in JSON, its keys
// the proto field names. Only the shape is checked here; the values are the server's.
#pragma once

#include <string>

#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::cli {

// Throws UsageError for an unreadable file, an unknown key or a value of the wrong type.
gearrattle::v1::DrivelineSpec DrivelineSpecFromFile(const std::string& path, const std::string& flag);

}  // namespace gearrattle::cli
