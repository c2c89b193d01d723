#include "dynamics_json.h"

#include "json_output.h"
#include "result_json.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

std::string Name(const google::protobuf::EnumDescriptor* type, int number) {
  return EnumValueName(type->FindValueByNumber(number));
}

// What an AttractorResult adds to an object: its fields, and the largest exponent on
// its own; the period only means something for a periodic attractor.
void AddAttractor(const v1::AttractorResult& result, Json* json) {
  AddFlatFields(result, json);
  if (result.verdict() != v1::ATTRACTOR_VERDICT_PERIODIC) (*json)["multiplicity"] = nullptr;
  (*json)["lyapunov_max"] = result.exponents().empty() ? Json(nullptr) : Json(result.exponents(0));
}

void AddRunDescription(const char* kind, Json params, Json* json) {
  (*json)["kind"] = kind;
  (*json)["params"] = std::move(params);
}

}  // namespace

Json OrbitResponseToJson(const v1::SteadyStateResponse& response, Json params) {
  Json json = SteadyResponseToJson(response, Json::object());
  json.erase("params");
  AddRunDescription(kOrbitKind, std::move(params), &json);
  return json;
}

Json BranchPointToJson(const v1::BranchPoint& point, const std::string& name, Json params) {
  Json json = FlatJson(point);
  json[name] = point.value();
  json["parameter"] = name;
  json["event"] = point.event() == v1::BRANCH_EVENT_NONE
                      ? Json(nullptr)
                      : Json(Name(v1::BranchEvent_descriptor(), point.event()));
  AddRunDescription(kContinueKind, std::move(params), &json);
  return json;
}

Json LyapunovResponseToJson(const v1::LyapunovResponse& response, Json params) {
  Json json = Json::object();
  AddAttractor(response.result(), &json);
  json["cache_key"] = response.cache_key();
  json["cache_hit"] = response.cache_hit();
  json["resolved"] = FlatJson(response.model());
  AddRunDescription(kLyapunovKind, std::move(params), &json);
  return json;
}

Json DiagramPointToJson(const v1::DiagramPoint& point, const std::string& name, Json params) {
  Json json = Json::object();
  json["index"] = point.index();
  json["value_index"] = point.value_index();
  json["parameter"] = name;
  json[name] = point.value();
  json["value"] = point.value();
  json["direction"] = Name(v1::DiagramDirection_descriptor(), point.direction());
  json["valid"] = !point.has_invalid();
  if (point.has_invalid()) {
    json["violations"] = ViolationsJson(point.invalid());
  } else {
    AddAttractor(point.result(), &json);
    json["cache_key"] = point.cache_key();
    json["cache_hit"] = point.cache_hit();
  }
  AddRunDescription(kBifurcationKind, std::move(params), &json);
  return json;
}

}  // namespace gearrattle::cli
