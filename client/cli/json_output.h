// Proto results as JSON objects with flat, snake_case keys that carry their units
// (x_max_m, a_max_m_s2, ...), the form `steady --json`, `sweep --json` and `check` share.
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

// The keys of one steady orbit, shared by SteadyState and Sweep results: status,
// converged, outcome, periods_to_converge, multiplicity, the metrics, strobe_x_m and
// strobe_v_m_s (the last Poincare point; null when there is none) and the k-point cycle.
void AddOrbitFields(gearrattle::v1::SteadyOutcome outcome, int periods_to_converge,
                    int multiplicity,
                    const google::protobuf::RepeatedPtrField<gearrattle::v1::StrobePoint>& points,
                    const gearrattle::v1::OrbitMetrics& metrics, Json* out);

Json ResolvedModelToJson(const gearrattle::v1::ResolvedModel& model);
Json StatisticsToJson(const gearrattle::v1::SolverStatistics& statistics);

// The whole `steady --json` object; `params` (the inputs, see model_params_json.h) last.
Json SteadyResponseToJson(const gearrattle::v1::SteadyStateResponse& response, Json params);

Json DescribeResponseToJson(const gearrattle::v1::DescribeResponse& response, Json defaults);

}  // namespace gearrattle::cli
