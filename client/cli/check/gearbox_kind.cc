// A gearbox: `gearbox --file F --json` prints one line per gear ({"name": ..., the steady
// keys}) and then one with "total": true. The lines up to the total are one result, re-run
// by one call, but each gear and the totals are reported as cases of their own
// ("<case>/<gear>", "<case>/total"): a CI report then says which gear moved. Gears are
// matched by name, not by place (the server streams them as they finish); a gear that
// one side lacks is a mismatch of its own.
#include <algorithm>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "../errors.h"
#include "../gearbox_file.h"
#include "../gearbox_json.h"
#include "../params_json.h"
#include "kind_support.h"

namespace gearrattle::cli::kinds {
namespace v1 = gearrattle::v1;
namespace {

constexpr const char* kTotalPart = "total";

bool IsTotal(const Json& line) {
  const auto total = line.find("total");
  return total != line.end() && total->is_boolean() && total->get<bool>();
}

bool IsGearboxLine(const Json& output) {
  // A case of a reference file has a name too, but always with its expected values.
  if (output.contains("expected") || output.contains("result")) return false;
  return output.contains("total") || output.contains("name");
}

// The name and the total flag stay in the expected lines: they say which part a line is.
// A gear's index is its place in the request, which the name stands for.
bool DescribesGearboxLine(const std::string& key, const Json&) {
  return key == "index" || (key != "name" && DescribesAnyRun(key));
}

// A gearbox's lines end with its total.
bool ContinuesGearbox(const Json& last, const Json&) { return !IsTotal(last); }

std::string PartName(const Json& line) {
  if (IsTotal(line)) return kTotalPart;
  const auto name = line.find("name");
  return name != line.end() && name->is_string() ? name->get<std::string>() : "(unnamed)";
}

// The lines under their part names, in order; a name given twice gets "#2", "#3", ...
std::vector<std::pair<std::string, Json>> ByPart(const Json& lines) {
  std::vector<std::pair<std::string, Json>> parts;
  std::map<std::string, int> seen;
  for (const Json& line : lines) {
    const std::string name = PartName(line);
    const int count = ++seen[name];
    Json fields = line;
    fields.erase("name");
    fields.erase("total");
    parts.emplace_back(count == 1 ? name : name + "#" + std::to_string(count), std::move(fields));
  }
  return parts;
}

const Json* Find(const std::vector<std::pair<std::string, Json>>& parts, const std::string& name) {
  for (const auto& part : parts) {
    if (part.first == name) return &part.second;
  }
  return nullptr;
}

// A gear's scales are its own: b and w_n of the model it resolved to, as printed under
// "resolved" by the re-run; the run's (fallback) scales without one.
ToleranceContext GearContext(const Json* got, const ToleranceContext& run) {
  ToleranceContext context = run;
  if (got == nullptr || !got->contains("resolved") || !(*got)["resolved"].is_object()) {
    return context;
  }
  const Json& resolved = (*got)["resolved"];
  const auto positive = [&resolved](const char* key) {
    const auto value = resolved.find(key);
    return value != resolved.end() && value->is_number() && value->get<double>() > 0.0
               ? value->get<double>()
               : 0.0;
  };
  if (positive("half_backlash_m") > 0.0) context.half_backlash_m = positive("half_backlash_m");
  if (positive("natural_frequency_rad_s") > 0.0) {
    context.natural_frequency_rad_s = positive("natural_frequency_rad_s");
  }
  return context;
}

std::vector<ResultPart> GearboxParts(const ResultKind& kind, const Json& expected_lines,
                                     const KindRun& run, const Json& overrides) {
  const auto expected = ByPart(expected_lines);
  const auto got = ByPart(run.printed);
  const auto part = [&](const std::string& name, const Json* expected_line, const Json* got_line) {
    const Json& row = expected_line != nullptr ? *expected_line : *got_line;
    ComparisonRules rules = kind.RulesFor(row, GearContext(got_line, run.context), overrides);
    if (name == kTotalPart) rules.defaults = &GearboxTotalTolerances();
    return ResultPart{name, expected_line != nullptr ? *expected_line : Json(),
                      got_line != nullptr ? *got_line : Json(), std::move(rules)};
  };
  std::vector<ResultPart> parts;
  for (const auto& [name, line] : expected) parts.push_back(part(name, &line, Find(got, name)));
  for (const auto& [name, line] : got) {
    if (Find(expected, name) == nullptr) parts.push_back(part(name, nullptr, &line));
  }
  return parts;
}

Request ReadGearbox(const Json& params, const std::string& context) {
  return std::make_shared<v1::GearboxRequest>(GearboxRequestFromJson(params, context));
}

Json GearboxParams(const google::protobuf::Message& request) {
  return GearboxFileJson(static_cast<const v1::GearboxRequest&>(request));
}

// Each gear's model over the server's defaults; the steady options stay as given (as for
// a steady state, pinned_request.h).
Request GearboxWithDefaults(const v1::DescribeResponse& describe,
                            const google::protobuf::Message& message) {
  auto request =
      std::make_shared<v1::GearboxRequest>(static_cast<const v1::GearboxRequest&>(message));
  for (v1::GearboxGear& gear : *request->mutable_gears()) {
    *gear.mutable_model() = MergeOverDefaults(describe, gear.model());
  }
  return request;
}

// The gearbox file of saved lines: each gear's line carries its whole request. The lines
// come in the order the server finished the gears; the file lists them in the order of
// the request (each line's "index"), so that pinning the same lines twice gives one file.
Json GearboxParamsOfLines(const std::vector<Json>& lines) {
  std::vector<std::pair<std::int64_t, std::pair<std::string, Json>>> indexed;
  for (const Json& line : lines) {
    if (IsTotal(line) || !line.contains("params")) continue;
    const std::int64_t index = line.contains("index") && line["index"].is_number_integer()
                                   ? line["index"].get<std::int64_t>()
                                   : static_cast<std::int64_t>(indexed.size());
    indexed.push_back({index, {PartName(line), line["params"]}});
  }
  std::stable_sort(indexed.begin(), indexed.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::pair<std::string, Json>> gears;
  for (auto& [index, gear] : indexed) gears.push_back(std::move(gear));
  return GearboxFileOfGears(gears);
}

KindRun RunGearbox(const google::protobuf::Message& message, v1::GearRattle::Stub& stub,
                   const GlobalOptions& global) {
  const auto& request = static_cast<const v1::GearboxRequest&>(message);
  grpc::ClientContext context;
  ApplyDeadline(global, kDefaultUnaryTimeoutS, &context);
  auto reader = stub.Gearbox(&context, request);
  // Each gear's scales come from its own line (GearContext); these are the fallback.
  KindRun run{Json::array(), ContextOf(v1::ResolvedModel())};
  // The gears arrive as they finish; in the request's order, a pinned gearbox is the
  // same file from one pin to the next.
  std::map<std::uint64_t, Json> gears;
  Json total;
  v1::GearboxResponse response;
  while (reader->Read(&response)) {
    if (response.has_gear()) gears[response.gear().index()] = GearLineJson(response.gear(), Json());
    if (response.has_total()) total = GearboxTotalJson(response.total());
  }
  const grpc::Status status = reader->Finish();
  if (!status.ok()) throw RpcFailure("Gearbox on " + global.server, status);
  for (auto& [index, line] : gears) run.printed.push_back(std::move(line));
  if (!total.is_null()) run.printed.push_back(std::move(total));
  return run;
}

}  // namespace

ResultKind GearboxKind() {
  return {.name = "gearbox",
          .row_noun = "gear",
          .recognises = &IsGearboxLine,
          .describes = &DescribesGearboxLine,
          .continues = &ContinuesGearbox,
          .read_request = &ReadGearbox,
          .params_of = &GearboxParams,
          .params_of_lines = &GearboxParamsOfLines,
          .with_defaults = &GearboxWithDefaults,
          .run = &RunGearbox,
          .tolerances = &SteadyResultTolerances,
          .parts = &GearboxParts,
          .summary_tolerances = &GearboxTotalTolerances};
}

}  // namespace gearrattle::cli::kinds
