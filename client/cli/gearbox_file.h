// The gearbox file of `gearrattle gearbox --file` (docs/cli.md, examples/gearbox/), read
// into a GearboxRequest and written back from one; `check` and `pin` keep a gearbox's
// request in the same form, under its case's "params".
//   {"common": {params every gear shares: the shaft, its harmonics, steady options},
//    "gears": [{"name": "1st", params of this gear}, ...]}
// with the params keys of `steady --json` ("params"); a gear's own keys win over the
// common ones. Steady options (max_periods, ...) hold for the whole call, so they go in
// "common" only.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "cli_json.h"
#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::cli {

// Throws UsageError naming `where` (the file, or the case) and the offending key.
gearrattle::v1::GearboxRequest GearboxRequestFromJson(const Json& file, const std::string& where);

// The file of a request: its steady options under "common", each gear's whole model
// under its own entry. Reading it back gives the same request.
Json GearboxFileJson(const gearrattle::v1::GearboxRequest& request);

// The file of gears each given with its whole params (as a gear's line of `gearbox
// --json` prints them): the steady options, one set for the whole call, under "common".
Json GearboxFileOfGears(const std::vector<std::pair<std::string, Json>>& named_params);

}  // namespace gearrattle::cli
