// The steady orbits: `steady --json`, each line of `sweep --json` (re-run alone, by
// SteadyState, from the point's own params) and `orbit --json` (PeriodicOrbit), and a
// coupled system's steady state and orbit (`--system`). Steady
// states and sweep lines predate the "kind" key, so they are also recognised by shape.
#include <set>

#include "../dynamics_json.h"
#include "../json_output.h"
#include "../server_calls.h"
#include "../system_json.h"
#include "kind_support.h"

namespace gearrattle::cli::kinds {
namespace v1 = gearrattle::v1;
namespace {

bool IsSweepLine(const Json& output) { return output.contains("inner_index"); }

bool DescribesSteady(const std::string& key, const Json&) { return DescribesAnyRun(key); }

bool DescribesSweepLine(const std::string& key, const Json& output) {
  static const std::set<std::string> keys = {
      "index",     "inner_index",     "outer_index", "value", "outer_value",
      "parameter", "outer_parameter", "valid",       "error", "continuation",
  };
  return DescribesAnyRun(key) || keys.count(key) > 0 || IsParameterCopy(key, output, "parameter") ||
         IsParameterCopy(key, output, "outer_parameter");
}

KindRun RunSteady(const google::protobuf::Message& message, v1::GearRattle::Stub& stub,
                  const GlobalOptions& global) {
  const auto& request = static_cast<const v1::SteadyStateRequest&>(message);
  if (request.has_system()) {
    const v1::SteadyStateResponse response =
        CallSystemSteadyState(stub, global, request.system(), request.options());
    // A system's scales come from its own orbit (default_tolerances.h).
    return {SystemSteadyPrinted(response, request), ToleranceContext{}};
  }
  const v1::SteadyStateResponse response =
      CallSteadyState(stub, global, request.model(), request.options());
  return {SteadyResponseToJson(response, Json::object()), ContextOf(response.model())};
}

KindRun RunOrbit(const google::protobuf::Message& message, v1::GearRattle::Stub& stub,
                 const GlobalOptions& global) {
  const auto& request = static_cast<const v1::PeriodicOrbitRequest&>(message);
  const v1::SteadyStateResponse response = CallPeriodicOrbit(stub, global, request);
  if (request.has_system()) {
    // A system's scales come from its own orbit (default_tolerances.h).
    return {SystemSteadyResponseToJson(response, request.system()), ToleranceContext{}};
  }
  return {OrbitResponseToJson(response, Json::object()), ContextOf(response.model())};
}

}  // namespace

ResultKind SteadyKind() {
  return {.name = "steady",
          .describes = &DescribesSteady,
          .read_request = &ReadRequestAs<v1::SteadyStateRequest>,
          .with_defaults = &WithDefaultsAs<v1::SteadyStateRequest>,
          .run = &RunSteady,
          .tolerances = &SteadyResultTolerances};
}

ResultKind SweepKind() {
  ResultKind kind = SteadyKind();
  kind.name = "sweep";
  kind.recognises = &IsSweepLine;
  kind.describes = &DescribesSweepLine;
  return kind;
}

ResultKind OrbitKind() {
  return {.name = kOrbitKind,
          .describes = &DescribesSteady,
          .read_request = &ReadRequestAs<v1::PeriodicOrbitRequest>,
          .with_defaults = &WithDefaultsAs<v1::PeriodicOrbitRequest>,
          .run = &RunOrbit,
          .tolerances = &SteadyResultTolerances};
}

// A system's steady state and orbit: the same runs (they take either request), compared
// by the system's rules.
ResultKind SystemSteadyKind() {
  return SystemVariantOf(SteadyKind(), kSystemSteadyKind, &SystemSteadyTolerances);
}

ResultKind SystemOrbitKind() {
  return SystemVariantOf(OrbitKind(), kSystemOrbitKind, &SystemSteadyTolerances);
}

}  // namespace gearrattle::cli::kinds
