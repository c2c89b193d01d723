#include "driveline_answer.h"

#include <google/protobuf/util/json_util.h>

#include <string>

#include "errors.h"
#include "json_output.h"

namespace gearrattle::cli {

Json Printed(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string text;
  if (!google::protobuf::util::MessageToJsonString(message, &text, options).ok()) {
    throw UsageError("cannot print the answer as JSON");
  }
  return Json::parse(text);
}

void AddDrivelineOutcome(const gearrattle::v1::SystemSteadyResult& r, Json* out) {
  (*out)["outcome"] = SteadyOutcomeName(r.outcome());
  (*out)["converged"] = r.converged();
  (*out)["multiplicity"] = r.multiplicity();
  (*out)["averaged_periods"] = r.averaged_periods();
  (*out)["stable"] = r.stable();
}

Json DrivelineAnswerJson(const gearrattle::v1::SteadyStateResponse& response, const Json& params) {
  const gearrattle::v1::SystemSteadyResult& r = response.system_result();
  Json out = Json::object();
  if (!params.is_null()) {
    out["kind"] = kDrivelineKind;
    out["params"] = params;
  }
  AddDrivelineOutcome(r, &out);
  out["message"] = r.message();
  out["cache_key"] = response.cache_key();
  out["cache_hit"] = response.cache_hit();
  out["driveline"] = Printed(response.driveline_result());
  out["system_result"] = Printed(r);
  out["resolved_system"] = Printed(response.resolved_system());
  return out;
}

}  // namespace gearrattle::cli
