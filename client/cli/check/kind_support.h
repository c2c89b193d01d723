// What the entries of the kind table (result_kinds.cc) share: the keys every printed
// object has that describe its run, reading a params object into a request of a given
// type, and the tolerance scales of a resolved model. Each kind's own functions live in
// its file (steady_kinds.cc, branch_kind.cc, attractor_kinds.cc, gearbox_kind.cc).
#pragma once

#include <memory>
#include <string>

#include "../params_json.h"
#include "../pinned_request.h"
#include "result_kind.h"

namespace gearrattle::cli::kinds {

// params, kind, name, cache_key, cache_hit, wall_time_s, message, resolved, statistics,
// tolerances: what any printed object may carry besides its result.
bool DescribesAnyRun(const std::string& key);

// The kind of a coupled system's result beside the gear pair's `base`, whose run takes
// either request: named `name`, compared by `tolerances`, and (for a one-object kind,
// which prints a copy of the system) described by DescribesSystemRun.
ResultKind SystemVariantOf(ResultKind base, const char* name,
                           const std::vector<ToleranceRule>& (*tolerances)());

// Whether a printed object says it is `kind`'s.
bool HasKind(const Json& output, const char* kind);

// Whether `key` is where a line repeats its parameter's value: the name held by its
// `parameter_key` ("frequency_hz" for "parameter": "frequency_hz").
bool IsParameterCopy(const std::string& key, const Json& output, const char* parameter_key);

template <typename Message>
Request ReadRequestAs(const Json& params, const std::string& context) {
  auto request = std::make_shared<Message>();
  RequestFromParamsJson(params, request.get(), context);
  return request;
}

template <typename Message>
Request WithDefaultsAs(const gearrattle::v1::DescribeResponse& describe,
                       const google::protobuf::Message& request) {
  return std::make_shared<Message>(
      WithServerDefaults(describe, static_cast<const Message&>(request)));
}

// A request of a file complete as given (a coupled system, a driveline): no server
// default is pinned.
template <typename Message>
Request AsGivenAs(const gearrattle::v1::DescribeResponse&, const google::protobuf::Message& request) {
  return std::make_shared<Message>(static_cast<const Message&>(request));
}

// b and w_n of a resolved model (with fallbacks for a server that leaves it empty).
ToleranceContext ContextOf(const gearrattle::v1::ResolvedModel& model);

// The entries of the table.
ResultKind SteadyKind();
ResultKind SweepKind();
ResultKind OrbitKind();
ResultKind ContinueKind();
ResultKind LyapunovKind();
ResultKind BifurcationKind();
ResultKind GearboxKind();
ResultKind SystemSteadyKind();
ResultKind SystemContinueKind();
ResultKind SystemLyapunovKind();
ResultKind SystemOrbitKind();
ResultKind SystemBifurcationKind();
ResultKind SystemSweepKind();
ResultKind DrivelineKind();

}  // namespace gearrattle::cli::kinds
