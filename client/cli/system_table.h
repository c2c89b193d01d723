// The readable answer of `steady --system` and `orbit --system`: the result, then a line
// per coordinate and per clearance.
#pragma once

#include <ostream>

#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::cli {

void PrintSystemSteadyTable(const gearrattle::v1::SteadyStateResponse& response, std::ostream& out);

}  // namespace gearrattle::cli
