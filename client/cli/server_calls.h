// The unary calls several commands make, each with its deadline and its failure turned
// into an RpcFailure (exit 3).
#pragma once

#include <optional>
#include <string>

#include "cli_json.h"
#include "connection.h"
#include "gearrattle/v1/gearrattle.grpc.pb.h"

namespace gearrattle::cli {

gearrattle::v1::SteadyStateResponse CallSteadyState(gearrattle::v1::GearRattle::Stub& stub,
                                                    const GlobalOptions& global,
                                                    const gearrattle::v1::ModelSpec& model,
                                                    const gearrattle::v1::SteadyOptions& options);
// A SteadyState request as built (a driveline's: `driveline` and `options`).
gearrattle::v1::SteadyStateResponse CallSteadyStateRequest(
    gearrattle::v1::GearRattle::Stub& stub, const GlobalOptions& global,
    const gearrattle::v1::SteadyStateRequest& request);
// A coupled system's steady state (the request's `system`).
gearrattle::v1::SteadyStateResponse CallSystemSteadyState(
    gearrattle::v1::GearRattle::Stub& stub, const GlobalOptions& global,
    const gearrattle::v1::SystemSpec& system, const gearrattle::v1::SteadyOptions& options);

gearrattle::v1::DescribeResponse CallDescribe(gearrattle::v1::GearRattle::Stub& stub,
                                              const GlobalOptions& global);

gearrattle::v1::SteadyStateResponse CallPeriodicOrbit(
    gearrattle::v1::GearRattle::Stub& stub, const GlobalOptions& global,
    const gearrattle::v1::PeriodicOrbitRequest& request);

gearrattle::v1::LyapunovResponse CallLyapunov(gearrattle::v1::GearRattle::Stub& stub,
                                              const GlobalOptions& global,
                                              const gearrattle::v1::LyapunovRequest& request);

// What a printed "params" object lacks when Describe fails.
inline constexpr const char* kParamsWithoutDefaults =
    "without the server's defaults, \"params\" lists only the inputs given explicitly";

// Describe, or nullopt with a warning on stderr saying what goes without it (`without`,
// e.g. "\"params\" lists only the inputs given explicitly").
std::optional<gearrattle::v1::DescribeResponse> FetchDescribe(
    gearrattle::v1::GearRattle::Stub& stub, const GlobalOptions& global,
    const std::string& without);

// The server's Describe answer (its defaults), or nullopt (with a warning on stderr) when
// Describe fails: the caller then reports only the inputs that were set explicitly.
std::optional<gearrattle::v1::DescribeResponse> FetchServerDefaults(
    gearrattle::v1::GearRattle::Stub& stub, const GlobalOptions& global);

// The params object of a request: every input, defaults included when known.
Json FullParams(const std::optional<gearrattle::v1::DescribeResponse>& defaults,
                const gearrattle::v1::ModelSpec& request,
                const gearrattle::v1::SteadyOptions& options);

}  // namespace gearrattle::cli
