// A driveline's answer as JSON, for `driveline --json` and `gearbox --coupled --json`:
// every field of its messages, zeros included, under the proto names.
#pragma once

#include <google/protobuf/message.h>

#include "../cli_json.h"
#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::cli {

Json Printed(const google::protobuf::Message& message);

// {"outcome", "converged", "multiplicity", "averaged_periods", "stable", "message",
//  "cache_key", "cache_hit", "driveline", "system_result", "resolved_system"}.
Json DrivelineAnswerJson(const gearrattle::v1::SteadyStateResponse& response);

}  // namespace gearrattle::cli
