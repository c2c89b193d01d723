// A coupled system's steady state: `steady --system --json` (kind "system_steady"), re-run
// by SteadyState with the request's system. A system file is complete as given (no server
// default fills it). The system's branches and attractors are kinds of branch_kind.cc
// and attractor_kinds.cc, whose runs take either request.
#include "../server_calls.h"
#include "../system_json.h"
#include "kind_support.h"

namespace gearrattle::cli::kinds {
namespace v1 = gearrattle::v1;
namespace {

// "system" is the printed copy of the request's system (its params hold the same).
bool DescribesSystemRun(const std::string& key, const Json&) {
  return DescribesAnyRun(key) || key == "system";
}

KindRun RunSystemSteady(const google::protobuf::Message& message, v1::GearRattle::Stub& stub,
                        const GlobalOptions& global) {
  const auto& request = static_cast<const v1::SteadyStateRequest&>(message);
  const v1::SteadyStateResponse response =
      CallSystemSteadyState(stub, global, request.system(), request.options());
  // The scales of a system's tolerances come from its own orbit (default_tolerances.h).
  return {SystemSteadyPrinted(response, request), ToleranceContext{}};
}

}  // namespace

ResultKind SystemSteadyKind() {
  return {.name = kSystemSteadyKind,
          .describes = &DescribesSystemRun,
          .read_request = &ReadRequestAs<v1::SteadyStateRequest>,
          .with_defaults = &WithDefaultsAs<v1::SteadyStateRequest>,
          .run = &RunSystemSteady,
          .tolerances = &SystemSteadyTolerances};
}

}  // namespace gearrattle::cli::kinds
