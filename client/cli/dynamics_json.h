// The JSON objects of the dynamics commands: `orbit --json`, each line of `continue
// --json` and of `bifurcation --json`, and `lyapunov --json`. Results are flattened by
// the rules of result_json.h; around them come the run's description: "kind" (the
// command that printed it, which `check` reads to re-run it) and "params" (the whole
// request, pinned_request.h) last. `check` re-runs a saved output through the same
// functions, so what it compares is exactly what the command prints.
#pragma once

#include <string>

#include "cli_json.h"
#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::cli {

// The "kind" values, one per command.
inline constexpr const char* kOrbitKind = "orbit";
inline constexpr const char* kContinueKind = "continue";
inline constexpr const char* kLyapunovKind = "lyapunov";
inline constexpr const char* kBifurcationKind = "bifurcation";

// The keys of `steady --json`, then "kind" and "params".
Json OrbitResponseToJson(const gearrattle::v1::SteadyStateResponse& response, Json params);

// index, the orbit's keys, the value under the parameter's `name` and as "value",
// "parameter", "event" (null or its name), the doubled branch's start at a doubling,
// "kind" and "params".
Json BranchPointToJson(const gearrattle::v1::BranchPoint& point, const std::string& name,
                       Json params);

// The AttractorResult's keys ("multiplicity" null unless periodic), lyapunov_max,
// cache_key, cache_hit, resolved, "kind" and "params".
Json LyapunovResponseToJson(const gearrattle::v1::LyapunovResponse& response, Json params);

// index, value_index, parameter, the value (under `name` and as "value"), direction,
// valid, then the attractor's keys or "violations"; cache_key, cache_hit, "kind" and
// "params".
Json DiagramPointToJson(const gearrattle::v1::DiagramPoint& point, const std::string& name,
                        Json params);

}  // namespace gearrattle::cli
