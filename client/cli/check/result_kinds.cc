// The table of result kinds (result_kind.h). To add one: a file with its functions (as
// steady_kinds.cc), its default tolerances with their reasons (default_tolerances.h),
// and an entry here; check, pin and --list-tolerances then handle it.
#include "result_kind.h"

#include "../errors.h"
#include "kind_support.h"

namespace gearrattle::cli {
namespace {

std::vector<ResultKind> Table() {
  return {kinds::SteadyKind(),   kinds::SweepKind(),       kinds::OrbitKind(),
          kinds::ContinueKind(), kinds::LyapunovKind(),    kinds::BifurcationKind(),
          kinds::GearboxKind(),  kinds::SystemSteadyKind(), kinds::SystemContinueKind(),
          kinds::SystemLyapunovKind(), kinds::SystemOrbitKind(), kinds::SystemBifurcationKind(),
          kinds::SystemSweepKind(), kinds::DrivelineKind()};
}

std::string KindNames() {
  std::string names;
  for (const ResultKind& kind : ResultKinds())
    names += (names.empty() ? "" : ", ") + std::string(kind.name);
  return names;
}

}  // namespace

const std::vector<ResultKind>& ResultKinds() {
  static const std::vector<ResultKind> kinds = Table();
  return kinds;
}

const ResultKind& KindNamed(const std::string& name, const std::string& where) {
  for (const ResultKind& kind : ResultKinds()) {
    if (name == kind.name) return kind;
  }
  throw UsageError(where + ": unknown kind '" + name + "'; known: " + KindNames());
}

const ResultKind& KindOf(const Json& output, const std::string& where) {
  if (output.contains("kind")) {
    if (!output["kind"].is_string()) throw UsageError(where + ": \"kind\" must be a string");
    return KindNamed(output["kind"].get<std::string>(), where);
  }
  // Outputs without a "kind" key (steady, sweep, gearbox): their shape tells them apart.
  for (const ResultKind& kind : ResultKinds()) {
    if (kind.recognises != nullptr && kind.recognises(output)) return kind;
  }
  return KindNamed("steady", where);
}

Json ExpectedFromOutput(const ResultKind& kind, const Json& output) {
  Json expected = Json::object();
  for (const auto& [key, value] : output.items()) {
    if (!kind.describes(key, output)) expected[key] = value;
  }
  return expected;
}

ComparisonRules ResultKind::RulesFor(const Json& expected_row, const ToleranceContext& context,
                                     const Json& overrides) const {
  ComparisonRules rules;
  rules.defaults = &tolerances();
  rules.overrides = overrides;
  rules.context = context;
  if (at_event != nullptr && at_event(expected_row)) rules.widening = BranchEventWidening().factor;
  return rules;
}

}  // namespace gearrattle::cli
