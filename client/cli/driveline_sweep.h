// A driveline's sweep (`driveline --sweep PATH`, `sweep --driveline FILE --param PATH`):
// one Sweep call over paths of the driveline (one axis or two), its points printed in
// index order once all are in, as a table (the rattle index of every contact per point)
// or a JSON object per point.
#pragma once

#include <string>

#include "connection.h"
#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::cli {

// "none", "forward" or "backward"; a UsageError names --continuation otherwise.
gearrattle::v1::Continuation ParseContinuation(const std::string& name);

// Runs `request` (its driveline set) and prints it; the exit code: 0, or 3 when a point
// was rejected (its "invalid" names the field) or could not be computed.
int RunDrivelineSweepRequest(const gearrattle::v1::SweepRequest& request, bool json,
                             const GlobalOptions& global);

}  // namespace gearrattle::cli
