#include "case_check.h"

#include <chrono>

#include "../errors.h"
#include "../rpc_errors.h"

namespace gearrattle::cli {
namespace {

// A part that one side lacks: one mismatch, named after the kind's rows ("(gear)").
FieldComparison MissingPart(const ResultKind& kind, const ResultPart& part) {
  const bool in_reference = !part.expected.is_null();
  std::string field = "(";  // built up: GCC 12's -Wrestrict misfires on "(" + std::string
  field += kind.row_noun;
  field += ")";
  return {field, in_reference ? "present" : "(not in the reference)",
          in_reference ? "(not in the re-run)" : "present", "", "exact",
          FieldComparison::Verdict::kMismatch};
}

std::vector<FieldComparison> CompareWhole(const ReferenceCase& reference, const KindRun& run) {
  const ResultKind& kind = *reference.kind;
  if (!kind.has_rows()) {
    return CompareFields(reference.expected, run.printed,
                         kind.RulesFor(reference.expected, run.context, reference.tolerances));
  }
  return CompareRows(reference.expected, run.printed, kind.row_noun,
                     [&](const Json& expected_row) {
                       return kind.RulesFor(expected_row, run.context, reference.tolerances);
                     });
}

void Count(CaseResult* result) {
  for (const FieldComparison& row : result->fields) {
    switch (row.verdict) {
      case FieldComparison::Verdict::kOk: ++result->compared; break;
      case FieldComparison::Verdict::kMismatch:
        ++result->compared;
        ++result->mismatches;
        break;
      case FieldComparison::Verdict::kSkipped:
      case FieldComparison::Verdict::kNotComparable: ++result->skipped; break;
    }
  }
}

}  // namespace

CaseResult::Outcome CaseResult::outcome() const {
  if (!error.empty()) return Outcome::kError;
  return mismatches > 0 || compared == 0 ? Outcome::kFailed : Outcome::kPassed;
}

std::string CaseResult::Summary() const {
  if (!error.empty()) return "not run: " + error;
  if (compared == 0) {
    return "no field compared: every expected field is one the server does not return "
           "(skip), not comparable, or a _diagnostic; a check must compare something";
  }
  if (mismatches == 0) return std::to_string(compared) + " field(s) agree";
  std::string names;
  int listed = 0;
  for (const FieldComparison& row : fields) {
    if (row.verdict != FieldComparison::Verdict::kMismatch) continue;
    if (listed++ == 10) {
      names += ", ...";
      break;
    }
    names += (names.empty() ? "" : ", ") + row.field;
  }
  return std::to_string(mismatches) + " field(s) differ: " + names;
}

Request ReadRequest(const ReferenceCase& reference) {
  const ResultKind& kind = *reference.kind;
  if (kind.not_yet != nullptr) {
    throw UsageError("case '" + reference.name + "': " + kind.name +
                     " results cannot be re-run yet: " + kind.not_yet);
  }
  return kind.read_request(reference.params, "case '" + reference.name + "': params");
}

std::vector<CaseResult> CompareRun(const ReferenceCase& reference, KindRun run,
                                   double tolerance_scale) {
  run.context.scale = tolerance_scale;
  const ResultKind& kind = *reference.kind;
  std::vector<CaseResult> results;
  if (kind.parts == nullptr) {
    results.push_back(
        {.name = reference.name, .kind = kind.name, .fields = CompareWhole(reference, run)});
  } else {
    for (const ResultPart& part : kind.parts(kind, reference.expected, run, reference.tolerances)) {
      CaseResult result{.name = reference.name + "/" + part.name, .kind = kind.name};
      if (part.expected.is_null() || part.got.is_null()) {
        result.fields.push_back(MissingPart(kind, part));
      } else {
        result.fields = CompareFields(part.expected, part.got, part.rules);
      }
      results.push_back(std::move(result));
    }
  }
  for (CaseResult& result : results) Count(&result);
  return results;
}

std::vector<CaseResult> CheckCase(const ReferenceCase& reference,
                                  const google::protobuf::Message& request,
                                  gearrattle::v1::GearRattle::Stub& stub,
                                  const GlobalOptions& global, double tolerance_scale) {
  const auto started = std::chrono::steady_clock::now();
  std::vector<CaseResult> results;
  try {
    results = CompareRun(reference, reference.kind->run(request, stub, global), tolerance_scale);
  } catch (const RpcFailure& failure) {
    CaseResult result{.name = reference.name, .kind = reference.kind->name};
    result.error = std::string(failure.what()) + ": " + DescribeRpcStatus(failure.status());
    results = {std::move(result)};
  }
  // The parts of one run share its time.
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  for (CaseResult& result : results) result.seconds = seconds / static_cast<double>(results.size());
  return results;
}

}  // namespace gearrattle::cli
