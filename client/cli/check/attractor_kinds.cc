// Attractors: `lyapunov --json` (one object, re-run by Lyapunov) and a bifurcation
// diagram, the lines of `bifurcation --json` that share one params object (re-run by
// Bifurcation and compared row by row: each row's state is carried from the one before,
// so a row cannot be re-run alone).
#include <cmath>

#include "../axis_flags.h"
#include "../dynamics_json.h"
#include "../errors.h"
#include "../server_calls.h"
#include "../system_json.h"
#include "kind_support.h"

namespace gearrattle::cli::kinds {
namespace v1 = gearrattle::v1;
namespace {

bool DescribesAttractor(const std::string& key, const Json&) { return DescribesAnyRun(key); }

bool DescribesDiagramRow(const std::string& key, const Json& output) {
  return DescribesAnyRun(key) || key == "index" || key == "parameter" ||
         IsParameterCopy(key, output, "parameter");
}

KindRun RunLyapunov(const google::protobuf::Message& message, v1::GearRattle::Stub& stub,
                    const GlobalOptions& global) {
  const auto& request = static_cast<const v1::LyapunovRequest&>(message);
  const v1::LyapunovResponse response = CallLyapunov(stub, global, request);
  if (request.has_system() || request.has_driveline()) {
    // A system's scales come from its own states (default_tolerances.h); a driveline is
    // served as its resolved system.
    return {SystemLyapunovResponseToJson(response, request.system()), ToleranceContext{}};
  }
  return {LyapunovResponseToJson(response, Json::object()), ContextOf(response.model())};
}

KindRun RunDiagram(const google::protobuf::Message& message, v1::GearRattle::Stub& stub,
                   const GlobalOptions& global) {
  const auto& request = static_cast<const v1::BifurcationRequest&>(message);
  const bool system = request.has_system() || request.has_driveline();
  const std::string name = request.axis().system_parameter().empty()
                               ? ParameterName(request.axis().parameter())
                               : request.axis().system_parameter();
  grpc::ClientContext context;
  ApplyDeadline(global, kDefaultUnaryTimeoutS, &context);
  auto reader = stub.Bifurcation(&context, request);
  // The attractor rules take their scales from the rows themselves (no resolved model
  // comes with a diagram).
  KindRun run{Json::array(), ContextOf(v1::ResolvedModel())};
  v1::DiagramPoint point;
  while (reader->Read(&point)) {
    run.printed.push_back(system ? SystemDiagramPointToJson(point, name)
                                 : DiagramPointToJson(point, name, {}));
  }
  const grpc::Status status = reader->Finish();
  if (!status.ok()) throw RpcFailure("Bifurcation on " + global.server, status);
  return run;
}

}  // namespace

ResultKind LyapunovKind() {
  return {.name = kLyapunovKind,
          .describes = &DescribesAttractor,
          .read_request = &ReadRequestAs<v1::LyapunovRequest>,
          .with_defaults = &WithDefaultsAs<v1::LyapunovRequest>,
          .run = &RunLyapunov,
          .tolerances = &AttractorTolerances};
}

// A system's attractor: the same run, its states compared in their own scales.
ResultKind SystemLyapunovKind() {
  return SystemVariantOf(LyapunovKind(), kSystemLyapunovKind, &SystemAttractorTolerances);
}

// A system's diagram: the same run, its rows compared as system attractors.
ResultKind SystemBifurcationKind() {
  return SystemVariantOf(BifurcationKind(), kSystemBifurcationKind, &SystemAttractorTolerances);
}

ResultKind BifurcationKind() {
  return {.name = kBifurcationKind,
          .row_noun = "row",
          .describes = &DescribesDiagramRow,
          .read_request = &ReadRequestAs<v1::BifurcationRequest>,
          .with_defaults = &WithDefaultsAs<v1::BifurcationRequest>,
          .run = &RunDiagram,
          .tolerances = &AttractorTolerances};
}

}  // namespace gearrattle::cli::kinds
