// A coupled system's sweep: the lines of `sweep --system --json` that share one params
// object (kind "system_sweep"), re-run by Sweep and compared point by point (a point may
// start from its neighbour, so the sweep is one result; a system file is complete as
// given, so no server default is pinned). A system's other results are kinds of
// steady_kinds.cc, branch_kind.cc and attractor_kinds.cc, whose runs take either request.
#include <map>

#include "../axis_flags.h"
#include "../errors.h"
#include "../server_calls.h"
#include "../sweep_shards.h"
#include "../system_json.h"
#include "kind_support.h"

namespace gearrattle::cli::kinds {
namespace v1 = gearrattle::v1;
namespace {

bool DescribesSystemSweepLine(const std::string& key, const Json& output) {
  // "index" is the point's place, which the comparison names anyway ("point[12]").
  return DescribesAnyRun(key) || key == "index" || key == "outer_index" ||
         key == "parameter" || key == "outer_parameter" ||
         IsParameterCopy(key, output, "parameter") || IsParameterCopy(key, output, "outer_parameter");
}

KindRun RunSystemSweep(const google::protobuf::Message& message, v1::GearRattle::Stub& stub,
                       const GlobalOptions& global) {
  const auto& request = static_cast<const v1::SweepRequest&>(message);
  grpc::ClientContext context;
  ApplyDeadline(global, kDefaultUnaryTimeoutS, &context);
  auto reader = stub.Sweep(&context, request);
  std::map<std::uint64_t, Json> points;  // in index order, whatever order they came in
  const std::string outer = HasOuterAxis(request) ? SystemAxisName(request.outer()) : "";
  v1::SweepPoint point;
  while (reader->Read(&point)) {
    points[point.index()] = SystemSweepPointToJson(point, SystemAxisName(request.inner()), outer);
  }
  const grpc::Status status = reader->Finish();
  if (!status.ok()) throw RpcFailure("Sweep on " + global.server, status);
  KindRun run{Json::array(), ToleranceContext{}};
  for (auto& [index, line] : points) run.printed.push_back(std::move(line));
  return run;
}

}  // namespace

ResultKind SystemSweepKind() {
  return {.name = kSystemSweepKind,
          .row_noun = "point",
          .describes = &DescribesSystemSweepLine,
          .read_request = &ReadRequestAs<v1::SweepRequest>,
          .with_defaults = &AsGivenAs<v1::SweepRequest>,
          .run = &RunSystemSweep,
          .tolerances = &SystemSweepPointTolerances};
}


}  // namespace gearrattle::cli::kinds
