// A driveline's steady state: `driveline --json` (kind "driveline"), re-run by
// SteadyState with its driveline, and compared in physical terms: its outcome and
// stability, then every contact's, body's and power's field of its `driveline` object
// (default_tolerances.h). The resolved system and its orbit in the system's own terms
// describe the run: the resolution is a function of the pinned driveline, and the
// physical results read it whole (each mesh's gap, each body's coordinate, the powers
// from every coordinate's coefficients), so a change in either shows there. A driveline
// file is complete as given, so no server default is pinned.
#include "../driveline_answer.h"
#include "../server_calls.h"
#include "kind_support.h"

namespace gearrattle::cli::kinds {
namespace v1 = gearrattle::v1;
namespace {

bool DescribesDrivelineRun(const std::string& key, const Json&) {
  return DescribesAnyRun(key) || key == "system_result" || key == "resolved_system";
}

KindRun RunDriveline(const google::protobuf::Message& message, v1::GearRattle::Stub& stub,
                     const GlobalOptions& global) {
  const auto& request = static_cast<const v1::SteadyStateRequest&>(message);
  const v1::SteadyStateResponse response = CallSteadyStateRequest(stub, global, request);
  // The driveline's scales come from its own results (default_tolerances.h).
  return {DrivelineAnswerJson(response, RequestParamsJson(request)), ToleranceContext{}};
}

}  // namespace

ResultKind DrivelineKind() {
  return {.name = kDrivelineKind,
          .describes = &DescribesDrivelineRun,
          .read_request = &ReadRequestAs<v1::SteadyStateRequest>,
          .with_defaults = &AsGivenAs<v1::SteadyStateRequest>,
          .run = &RunDriveline,
          .tolerances = &DrivelineTolerances};
}

}  // namespace gearrattle::cli::kinds
