// A continuation branch: the lines of `continue --json` that share one params object
// form one result, re-run by Continue and compared point by point (events included); a
// system's branch (`continue --system`, kind system_continue) likewise.
#include <cmath>

#include "../axis_flags.h"
#include "../dynamics_json.h"
#include "../errors.h"
#include "../system_json.h"
#include "kind_support.h"

namespace gearrattle::cli::kinds {
namespace v1 = gearrattle::v1;
namespace {

bool DescribesBranchPoint(const std::string& key, const Json& output) {
  // "index" is the point's place, which the comparison names anyway ("point[12]").
  return DescribesAnyRun(key) || key == "index" || key == "parameter" ||
         IsParameterCopy(key, output, "parameter");
}

bool AtEvent(const Json& expected_row) {
  const auto event = expected_row.find("event");
  return event != expected_row.end() && !event->is_null();
}

// A gear pair's or a system's branch (the request says which).
KindRun RunBranch(const google::protobuf::Message& message, v1::GearRattle::Stub& stub,
                  const GlobalOptions& global) {
  const auto& request = static_cast<const v1::ContinueRequest&>(message);
  const bool system = request.has_system() || request.has_driveline();  // as its resolved system
  const std::string name = request.continuation().system_parameter().empty()
                               ? ParameterName(request.continuation().parameter())
                               : request.continuation().system_parameter();
  grpc::ClientContext context;
  ApplyDeadline(global, kDefaultUnaryTimeoutS, &context);
  auto reader = stub.Continue(&context, request);
  KindRun run{Json::array(), {}};
  v1::ContinueResponse response;
  while (reader->Read(&response)) {
    if (response.has_model()) run.context = ContextOf(response.model());
    if (!response.has_point()) continue;
    run.printed.push_back(system ? SystemBranchPointToJson(response.point(), name)
                                 : BranchPointToJson(response.point(), name, {}));
  }
  const grpc::Status status = reader->Finish();
  if (!status.ok()) throw RpcFailure("Continue on " + global.server, status);
  if (run.context.half_backlash_m == 0.0) run.context = ContextOf(v1::ResolvedModel());
  run.context.parameter_span =
      std::abs(request.continuation().stop() - request.continuation().start());
  return run;
}

ResultKind BranchKind() {
  return {.name = kContinueKind,
          .row_noun = "point",
          .describes = &DescribesBranchPoint,
          .read_request = &ReadRequestAs<v1::ContinueRequest>,
          .with_defaults = &WithDefaultsAs<v1::ContinueRequest>,
          .run = &RunBranch,
          .tolerances = &BranchPointTolerances,
          .at_event = &AtEvent};
}

}  // namespace

ResultKind ContinueKind() { return BranchKind(); }

// A system's branch: the same run and events, its points compared as system orbits.
ResultKind SystemContinueKind() {
  return SystemVariantOf(BranchKind(), kSystemContinueKind, &SystemBranchPointTolerances);
}

}  // namespace gearrattle::cli::kinds
