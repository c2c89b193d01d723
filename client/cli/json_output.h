// The JSON objects the commands print: a steady state (`steady --json`), a sweep point
// (`sweep --json`) and Describe (`describe --json`). Results are flattened by the rules
// of result_json.h; what describes the run rather than its result (cache key, resolved
// model, params) is added around them under fixed keys.
#pragma once

#include <string>

#include "cli_json.h"
#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::cli {

// Enum values without their prefix, lower case: IMPACT_STATUS_DOUBLE_SIDED -> double_sided.
std::string ImpactStatusName(gearrattle::v1::ImpactStatus status);
std::string SteadyOutcomeName(gearrattle::v1::SteadyOutcome outcome);
std::string RunOutcomeName(gearrattle::v1::RunOutcome outcome);
std::string ContactSideName(gearrattle::v1::ContactSide side);

// The "violations" of a point whose inputs the server rejected: a list of {field,
// description, derived} (a sweep point, a diagram row, a gear).
Json ViolationsJson(const gearrattle::v1::InvalidPoint& invalid);

// The whole `steady --json` object: the result's keys, then message, cache_key,
// cache_hit, "resolved" and `params` (the inputs, see params_json.h) last.
Json SteadyResponseToJson(const gearrattle::v1::SteadyStateResponse& response, Json params);

// One `sweep --json` line: index, inner_index, outer_index, parameter, its value under
// the parameter's name and as "value" (and the outer ones), valid, then the result's keys
// or, for a point whose inputs were rejected, "violations" (field, description, derived);
// cache_key and cache_hit; `params` (the point's inputs) last.
Json SweepPointToJson(const gearrattle::v1::SweepPoint& point, const std::string& inner_name,
                      const std::string& outer_name, Json params);

Json DescribeResponseToJson(const gearrattle::v1::DescribeResponse& response, Json defaults);

}  // namespace gearrattle::cli
