// A driveline's answer as JSON, for `driveline --json`, `gearbox --coupled --json` and
// check's kind "driveline": every field of its messages, zeros included, under the proto
// names.
#pragma once

#include <google/protobuf/message.h>

#include "cli_json.h"
#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::cli {

inline constexpr const char* kDrivelineKind = "driveline";

Json Printed(const google::protobuf::Message& message);

// "outcome", "converged", "multiplicity", "averaged_periods", "stable" of a driveline's
// system result, into `out`.
void AddDrivelineOutcome(const gearrattle::v1::SystemSteadyResult& r, Json* out);

// {"outcome", "converged", "multiplicity", "averaged_periods", "stable", "message",
//  "cache_key", "cache_hit", "driveline", "system_result", "resolved_system"}; with
// `params` (the request's, params_json.h), also "kind": "driveline" and "params", by
// which `check` re-runs it.
Json DrivelineAnswerJson(const gearrattle::v1::SteadyStateResponse& response,
                         const Json& params = Json());

}  // namespace gearrattle::cli
