// Field-by-field comparison of a result with its reference, with a stated tolerance per
// field: the reference file's for that field if it gives one, else the first default
// rule of the result's kind that matches (default_tolerances.h). Arrays are compared
// element by element (`field[i]`), their lengths exactly; a field the server does not
// return is skipped, as is one a rule declares not comparable (with its reason).
// Results made of rows (a branch, a diagram) are compared row by row, each row's fields
// named after it ("point[12].x_max_m"); rows that one side lacks are mismatches naming
// the first index where they differ in number.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "../cli_json.h"
#include "tolerance.h"

namespace gearrattle::cli {

struct FieldComparison {
  enum class Verdict { kOk, kMismatch, kSkipped, kNotComparable };
  std::string field;  // "x_max_m", "strobe_cycle_x_m[0]", "point[3].event", ...
  std::string expected;
  std::string got;
  std::string difference;  // |got - expected| for numbers, empty otherwise
  std::string tolerance;   // "exact", "<= 6.8e-14 (1e-9 b)", ...
  Verdict verdict;
};

// How one row (an object of fields) is compared.
struct ComparisonRules {
  const std::vector<ToleranceRule>* defaults = nullptr;
  Json overrides = Json::object();  // field -> tolerance, from the reference file
  ToleranceContext context;
  double widening = 1.0;  // multiplies the numeric defaults (never the file's tolerances)
};

// Compares every field of `expected` with the same field of `got`; `prefix` leads each
// field's name ("point[3]."). Throws UsageError for a malformed tolerance in the file.
std::vector<FieldComparison> CompareFields(const Json& expected, const Json& got,
                                           const ComparisonRules& rules,
                                           const std::string& prefix = "");

// Compares two lists of rows, row i with row i, each with the rules `rules_for` gives
// for its expected row; `noun` names the rows ("point").
std::vector<FieldComparison> CompareRows(
    const Json& expected_rows, const Json& got_rows, const std::string& noun,
    const std::function<ComparisonRules(const Json& expected_row)>& rules_for);

}  // namespace gearrattle::cli
