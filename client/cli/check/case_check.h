// One reference case re-run and compared: what `check` prints rows of its table for, and
// what becomes a test case of the JUnit report (one per reference case, or one per part
// of a result whose parts are cases of their own: each gear of a gearbox, its totals).
#pragma once

#include <string>
#include <vector>

#include "comparison.h"
#include "reference_file.h"

namespace gearrattle::cli {

struct CaseResult {
  enum class Outcome { kPassed, kFailed, kError };
  std::string name = {};
  std::string kind = {};
  std::vector<FieldComparison> fields = {};
  int compared = 0;
  int mismatches = 0;
  int skipped = 0;         // not returned by the server, or not comparable
  std::string error = {};  // the case could not be run: why (an RPC failure)
  double seconds = 0;      // of the re-run and the comparison

  // kError: not run; kFailed: a mismatch, or not one field compared (a check that
  // compares nothing must not pass); kPassed otherwise.
  Outcome outcome() const;
  // "2 field(s) differ: point[12].x_max_m, point[12].event", "no field compared", ...
  std::string Summary() const;
};

// The request a case pins (its params read by its kind); throws UsageError naming the
// case, also for a kind this client cannot re-run yet.
Request ReadRequest(const ReferenceCase& reference);

// Compares a re-run of `reference` with its expected values: one result, named after
// the case, or one per part ("<case>/<part>") for a kind with parts.
std::vector<CaseResult> CompareRun(const ReferenceCase& reference, KindRun run,
                                   double tolerance_scale);

// Re-runs `reference` through its kind (its request read beforehand) and compares the
// result (CompareRun); a run that fails is one result with its error.
std::vector<CaseResult> CheckCase(const ReferenceCase& reference,
                                  const google::protobuf::Message& request,
                                  gearrattle::v1::GearRattle::Stub& stub,
                                  const GlobalOptions& global, double tolerance_scale);

}  // namespace gearrattle::cli
