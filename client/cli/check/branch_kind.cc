// A continuation branch: the lines of `continue --json` that share one params object
// form one result, re-run by Continue and compared point by point (events included).
#include <cmath>

#include "../axis_flags.h"
#include "../dynamics_json.h"
#include "../errors.h"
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

KindRun RunBranch(const google::protobuf::Message& message, v1::GearRattle::Stub& stub,
                  const GlobalOptions& global) {
  const auto& request = static_cast<const v1::ContinueRequest&>(message);
  const std::string name = ParameterName(request.continuation().parameter());
  grpc::ClientContext context;
  ApplyDeadline(global, kDefaultUnaryTimeoutS, &context);
  auto reader = stub.Continue(&context, request);
  KindRun run{Json::array(), {}};
  v1::ContinueResponse response;
  while (reader->Read(&response)) {
    if (response.has_model()) run.context = ContextOf(response.model());
    if (response.has_point()) run.printed.push_back(BranchPointToJson(response.point(), name, {}));
  }
  const grpc::Status status = reader->Finish();
  if (!status.ok()) throw RpcFailure("Continue on " + global.server, status);
  if (run.context.half_backlash_m == 0.0) run.context = ContextOf(v1::ResolvedModel());
  run.context.parameter_span =
      std::abs(request.continuation().stop() - request.continuation().start());
  return run;
}

}  // namespace

ResultKind ContinueKind() {
  return {.name = kContinueKind,
          .row_noun = "point",
          .describes = &DescribesBranchPoint,
          .read_request = &ReadRequestAs<v1::ContinueRequest>,
          .with_defaults = &WithDefaultsAs<v1::ContinueRequest>,
          .run = &RunBranch,
          .tolerances = &BranchPointTolerances,
          .at_event = &AtEvent};
}

}  // namespace gearrattle::cli::kinds
