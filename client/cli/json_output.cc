#include "json_output.h"

#include "result_json.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;

std::string ImpactStatusName(v1::ImpactStatus status) {
  return EnumValueName(v1::ImpactStatus_descriptor()->FindValueByNumber(status));
}
std::string SteadyOutcomeName(v1::SteadyOutcome outcome) {
  return EnumValueName(v1::SteadyOutcome_descriptor()->FindValueByNumber(outcome));
}
std::string RunOutcomeName(v1::RunOutcome outcome) {
  return EnumValueName(v1::RunOutcome_descriptor()->FindValueByNumber(outcome));
}
std::string ContactSideName(v1::ContactSide side) {
  return EnumValueName(v1::ContactSide_descriptor()->FindValueByNumber(side));
}

Json SteadyResponseToJson(const v1::SteadyStateResponse& response, Json params) {
  Json json = FlatJson(response.result());
  json["cache_key"] = response.cache_key();
  json["cache_hit"] = response.cache_hit();
  json["resolved"] = FlatJson(response.model());
  json["params"] = std::move(params);
  return json;
}

Json ViolationsJson(const v1::InvalidPoint& invalid) {
  Json violations = Json::array();
  for (const v1::FieldViolation& v : invalid.violations()) violations.push_back(FlatJson(v));
  return violations;
}

Json SweepPointToJson(const v1::SweepPoint& point, const std::string& inner_name,
                      const std::string& outer_name, Json params) {
  Json json = Json::object();
  json["index"] = point.index();
  json["inner_index"] = point.inner_index();
  json["outer_index"] = point.outer_index();
  json["parameter"] = inner_name;
  json[inner_name] = point.inner_value();
  json["value"] = point.inner_value();
  if (!outer_name.empty()) {
    json["outer_parameter"] = outer_name;
    json[outer_name] = point.outer_value();
    json["outer_value"] = point.outer_value();
  }
  json["valid"] = !point.has_invalid();
  if (point.has_invalid()) {
    json["violations"] = ViolationsJson(point.invalid());
  } else {
    AddFlatFields(point.result(), &json);
    json["cache_key"] = point.cache_key();
    json["cache_hit"] = point.cache_hit();
  }
  json["params"] = std::move(params);
  return json;
}

Json DescribeResponseToJson(const v1::DescribeResponse& response, Json defaults) {
  Json json = Json::object();
  json["server_version"] = response.server_version();
  json["model_version"] = response.model_version();
  json["solver_version"] = response.solver_version();
  json["sundials_version"] = response.sundials_version();
  json["grpc_version"] = response.grpc_version();
  json["build"] = response.build();
  json["cache_backend"] = response.cache_backend();
  json["limits"] = FlatJson(response.limits());
  json["workers"] = response.workers();
  json["queue_capacity"] = response.queue_capacity();
  json["steady_defaults"] = FlatJson(response.steady_defaults());
  Json names = Json::array();
  for (const std::string& name : response.sweep_parameters()) names.push_back(name);
  json["sweep_parameters"] = std::move(names);
  json["defaults"] = std::move(defaults);
  return json;
}

}  // namespace gearrattle::cli
