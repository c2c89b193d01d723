// The kinds of result `check` compares and `pin` writes: one per command that prints
// JSON. Each entry says how to recognise its printed objects, which of their keys
// describe the run rather than its result, how to read a saved params object back into
// the request, how to re-run it (printing exactly what the command prints), and how to
// compare it (its default tolerances, with their reasons). A new kind of result is one
// more entry of the table in result_kinds.cc; nothing else in check or pin changes.
#pragma once

#include <google/protobuf/message.h>

#include <memory>
#include <string>
#include <vector>

#include "../cli_json.h"
#include "../connection.h"
#include "../params_json.h"
#include "comparison.h"
#include "default_tolerances.h"
#include "gearrattle/v1/gearrattle.grpc.pb.h"

namespace gearrattle::cli {

using Request = std::shared_ptr<const google::protobuf::Message>;

// A re-run: the printed form (one object, or the list of rows of a kind with rows) and
// the scales its tolerances need.
struct KindRun {
  Json printed;
  ToleranceContext context;
};

struct ResultKind;

// One part of a result that is reported as a case of its own (a gear of a gearbox, its
// totals): the part's expected and re-run values (null: the part is missing on that
// side) and how they are compared.
struct ResultPart {
  std::string name;  // "pinion_idler", "total"
  Json expected;
  Json got;
  ComparisonRules rules;
};

struct ResultKind {
  const char* name = nullptr;      // the "kind" key the command prints, and the command's name
  // "point": a result of several printed lines, each one such row; nullptr: one object.
  const char* row_noun = nullptr;
  // Whether a printed object without a "kind" key has this kind's shape (the outputs
  // that predate the key). A steady state is what is left.
  bool (*recognises)(const Json& output) = nullptr;
  // Whether `key` of a printed object describes the run (params, cache key, indices...)
  // rather than its result: such keys are never compared.
  bool (*describes)(const std::string& key, const Json& output) = nullptr;
  // For a kind with rows: whether a printed line belongs to the result the lines before
  // it began (`last`, its last line). nullptr: when both carry the same params.
  bool (*continues)(const Json& last, const Json& output) = nullptr;
  // The request a params object pins; throws UsageError naming `context`.
  Request (*read_request)(const Json& params, const std::string& context) = nullptr;
  // The params object of a request, which read_request reads back to the same request.
  Json (*params_of)(const google::protobuf::Message& request) = &RequestParamsJson;
  // For a kind with rows: the params of a result from its printed lines (a gearbox
  // prints each gear's own). nullptr: the first line's "params".
  Json (*params_of_lines)(const std::vector<Json>& lines) = nullptr;
  // The same request with the server's defaults written in (pinned_request.h).
  Request (*with_defaults)(const gearrattle::v1::DescribeResponse& describe,
                           const google::protobuf::Message& request) = nullptr;
  // Runs the request; throws RpcFailure when the call fails.
  KindRun (*run)(const google::protobuf::Message& request, gearrattle::v1::GearRattle::Stub& stub,
                 const GlobalOptions& global) = nullptr;
  // The default tolerances, tried in order.
  const std::vector<ToleranceRule>& (*tolerances)() = nullptr;
  // For a kind with rows: whether a row is a located event, where every numeric bound is
  // BranchEventWidening() times wider; nullptr for none.
  bool (*at_event)(const Json& expected_row) = nullptr;
  // For a kind whose rows are cases of their own, matched by name rather than by place
  // (a gearbox): the parts of one reference and its re-run. nullptr: the rows are
  // compared in order, as one case.
  std::vector<ResultPart> (*parts)(const ResultKind& kind, const Json& expected_rows,
                                   const KindRun& run, const Json& overrides) = nullptr;
  // The default tolerances of a summary row (a gearbox's totals), for --list-tolerances.
  const std::vector<ToleranceRule>& (*summary_tolerances)() = nullptr;
  // A kind this client knows of but cannot re-run yet: why, and where it would go.
  const char* not_yet = nullptr;

  bool has_rows() const { return row_noun != nullptr; }
  // How one expected row (or the one object) is compared.
  ComparisonRules RulesFor(const Json& expected_row, const ToleranceContext& context,
                           const Json& overrides) const;
};

// Every kind, in the order they are tried on a printed object.
const std::vector<ResultKind>& ResultKinds();

// The kind named `name`; throws UsageError listing the kinds.
const ResultKind& KindNamed(const std::string& name, const std::string& where);

// The kind a printed object belongs to (its "kind" key, or the shape of the outputs
// that predate it: a sweep line has "inner_index", a gearbox line a "name" or "total",
// anything else is a steady state).
const ResultKind& KindOf(const Json& output, const std::string& where);

// The values a printed object pins: every key but those that describe the run.
Json ExpectedFromOutput(const ResultKind& kind, const Json& output);

}  // namespace gearrattle::cli
