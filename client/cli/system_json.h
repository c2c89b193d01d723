// The JSON of a coupled system's steady state (`steady --system F --json`, docs/cli.md):
// one object with the steady keys that apply to a system, `strobe_state` (2N: q then q'),
// `coordinates` and `clearances` as lists of objects, and the system as solved.
#pragma once

#include <string>

#include "cli_json.h"
#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::cli {

Json SystemSteadyResultToJson(const gearrattle::v1::SystemSteadyResult& result);

// The result's keys, then cache_key, cache_hit and "system": the spec that was solved.
Json SystemSteadyResponseToJson(const gearrattle::v1::SteadyStateResponse& response,
                                const gearrattle::v1::SystemSpec& system);

// What `steady --system F --json` prints: the response as above with "kind":
// "system_steady" and "params", the request (RequestParamsJson) that `check` re-runs.
// The branch points and the Lyapunov answer carry "system_continue" and
// "system_lyapunov" with the params the command gives them.
inline constexpr const char* kSystemSteadyKind = "system_steady";
inline constexpr const char* kSystemContinueKind = "system_continue";
inline constexpr const char* kSystemLyapunovKind = "system_lyapunov";
inline constexpr const char* kSystemOrbitKind = "system_orbit";
inline constexpr const char* kSystemBifurcationKind = "system_bifurcation";
inline constexpr const char* kSystemSweepKind = "system_sweep";
Json SystemSteadyPrinted(const gearrattle::v1::SteadyStateResponse& response,
                         const gearrattle::v1::SteadyStateRequest& request);
// `orbit --system F --json`: the response with "kind": "system_orbit" and `params`.
Json SystemOrbitPrinted(const gearrattle::v1::SteadyStateResponse& response,
                        const gearrattle::v1::SystemSpec& system, const Json& params);

// A system's branch point (`continue --system F --json`, one per line): index, value,
// parameter, <parameter>: value, event, then the orbit's keys as `steady --system`'s
// (stable, multiplicity, floquet_multipliers, strobe_state, coordinates, clearances, ...).
// With `params` (not null): "kind": "system_continue" and "params" as well.
Json SystemBranchPointToJson(const gearrattle::v1::BranchPoint& point, const std::string& parameter,
                             const Json& params = Json());

// A system's sweep point (`sweep --system F --json`, one per line): index, value,
// parameter, <parameter>, valid, then the orbit's keys (or "violations"), cache_key and
// cache_hit.
// A 2-D sweep's points (`outer_parameter` not empty) also have outer_index, outer_value,
// outer_parameter and <outer_parameter>: value (index = outer_index * inner points +
// the inner one).
// With `params` (not null): "kind": "system_sweep" and "params" (the whole sweep's
// request: a point may start from its neighbour, so the sweep is what `check` re-runs).
Json SystemSweepPointToJson(const gearrattle::v1::SweepPoint& point, const std::string& parameter,
                            const std::string& outer_parameter = "", const Json& params = Json());

// A system's attractor: outcome, message, exponents (2N), exponent_uncertainty, verdict,
// multiplicity, periods_averaged, final_state (2N), strobe_states (rows of 2N),
// statistics and wall_time_s.
Json SystemAttractorToJson(const gearrattle::v1::AttractorResult& result);

// A system's diagram point (`bifurcation --system F --json`, one per line): index,
// value_index, direction, value, parameter, <parameter>, valid, then the attractor's keys
// (or "violations"), cache_key and cache_hit.
// With `params` (not null): "kind": "system_bifurcation" and "params" as well.
Json SystemDiagramPointToJson(const gearrattle::v1::DiagramPoint& point, const std::string& parameter,
                              const Json& params = Json());

// A system's Lyapunov answer: the attractor's keys, cache_key, cache_hit and the system.
// With `params` (not null): "kind": "system_lyapunov" and "params" as well.
Json SystemLyapunovResponseToJson(const gearrattle::v1::LyapunovResponse& response,
                                  const gearrattle::v1::SystemSpec& system,
                                  const Json& params = Json());

}  // namespace gearrattle::cli
