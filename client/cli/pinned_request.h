// A request as a saved output pins it: the server's defaults (from Describe) written in,
// so that re-running its params gives the same run whatever the defaults become.
//   - the model: every default (Describe.defaults), as `steady --json` has always done;
//   - the options of orbit (shooting_defaults), lyapunov (lyapunov_defaults) and
//     bifurcation (diagram_defaults, a diagram's own per-value defaults): Describe fills
//     every field of them;
//   - the continuation's optional fields (continuation_defaults: max_points and steps);
//   - never the steady-state options: Describe's x_tolerance_m is the exact solver's,
//     and pinning it would change a CVODE run, whose own default is looser.
#pragma once

#include <optional>

#include "cli_json.h"
#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::cli {

gearrattle::v1::SteadyStateRequest WithServerDefaults(const gearrattle::v1::DescribeResponse& d,
                                                      gearrattle::v1::SteadyStateRequest request);
gearrattle::v1::PeriodicOrbitRequest WithServerDefaults(
    const gearrattle::v1::DescribeResponse& d, gearrattle::v1::PeriodicOrbitRequest request);
gearrattle::v1::ContinueRequest WithServerDefaults(const gearrattle::v1::DescribeResponse& d,
                                                   gearrattle::v1::ContinueRequest request);
gearrattle::v1::LyapunovRequest WithServerDefaults(const gearrattle::v1::DescribeResponse& d,
                                                   gearrattle::v1::LyapunovRequest request);
gearrattle::v1::BifurcationRequest WithServerDefaults(const gearrattle::v1::DescribeResponse& d,
                                                      gearrattle::v1::BifurcationRequest request);

// The "params" object a command prints: the request with the server's defaults when
// Describe answered, else the inputs as given (params_json.h, RequestParamsJson).
template <typename Request>
Json PinnedParams(const std::optional<gearrattle::v1::DescribeResponse>& describe,
                  const Request& request);

}  // namespace gearrattle::cli
