// The JSON lines of `gearbox --json`: one per gear ({"index", "name", "valid", the steady
// result keys, "cache_key", "cache_hit", "resolved", "params"}, or "violations" for a gear
// the server rejected), then {"total": true, the totals}. `check` re-runs a saved gearbox
// through the same functions, so what it compares is exactly what the command prints.
#pragma once

#include "cli_json.h"
#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::cli {

// `params`: the gear's whole request (null: left out).
Json GearLineJson(const gearrattle::v1::GearResult& gear, Json params);

Json GearboxTotalJson(const gearrattle::v1::GearboxTotal& total);

}  // namespace gearrattle::cli
