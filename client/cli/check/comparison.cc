#include "comparison.h"

#include <algorithm>
#include <cmath>

#include "../errors.h"
#include "../number_parsing.h"
#include "../text_table.h"

namespace gearrattle::cli {
namespace {

struct Tolerance {
  bool exact = false;
  double absolute = 0.0;
  double relative = 0.0;
  std::string basis;  // where the numbers come from, for the table
};

bool StartsWith(const std::string& text, const char* prefix) { return text.rfind(prefix, 0) == 0; }

Tolerance DefaultTolerance(const std::string& field, const ToleranceContext& context) {
  static const char* const kExactFields[] = {"status", "outcome", "converged",
                                             "periods_to_converge", "multiplicity"};
  for (const char* exact : kExactFields) {
    if (field == exact) return {true, 0.0, 0.0, "exact"};
  }
  if (StartsWith(field, "entries_")) return {true, 0.0, 0.0, "exact"};
  const double b = context.half_backlash_m;
  if (StartsWith(field, "x_") || StartsWith(field, "strobe_x") ||
      StartsWith(field, "strobe_cycle_x")) {
    return {false, 1e-9 * b, 0.0, "1e-9 b"};
  }
  if (StartsWith(field, "strobe_v") || StartsWith(field, "strobe_cycle_v") ||
      StartsWith(field, "impact_velocities")) {
    return {false, 1e-9 * b * context.natural_frequency_rad_s, 0.0, "1e-9 b w_n"};
  }
  if (StartsWith(field, "a_") || StartsWith(field, "peak_")) return {false, 0.0, 1e-6, "1e-6 rel"};
  if (StartsWith(field, "fraction_")) return {false, 1e-9, 0.0, "1e-9 abs"};
  return {false, 0.0, 1e-9, "1e-9 rel"};
}

Tolerance ToleranceFromJson(const Json& spec, const std::string& field) {
  const std::string where = "tolerances." + field;
  if (spec.is_string() && spec.get<std::string>() == "exact") return {true, 0.0, 0.0, "exact"};
  if (spec.is_number() && spec.get<double>() >= 0.0) {
    return {false, spec.get<double>(), 0.0, "file"};
  }
  if (spec.is_object()) {
    Tolerance tolerance{false, 0.0, 0.0, "file"};
    for (const auto& [key, value] : spec.items()) {
      if (!value.is_number() || value.get<double>() < 0.0) {
        throw UsageError(where + "." + key + " must be a number >= 0, got " + value.dump());
      }
      if (key == "abs" || key == "absolute") {
        tolerance.absolute = value.get<double>();
      } else if (key == "rel" || key == "relative") {
        tolerance.relative = value.get<double>();
      } else {
        throw UsageError(where + ": unknown key '" + key + "' (allowed: abs, rel)");
      }
    }
    return tolerance;
  }
  throw UsageError(where +
                   " must be a number >= 0 (absolute), {\"abs\": x, \"rel\": y} or "
                   "\"exact\", got " +
                   spec.dump());
}

std::string ValueText(const Json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_float()) return FormatDouble(value.get<double>());
  return value.dump();
}

// The field's base name without an index: tolerances are given per field, not per element.
std::string BaseName(const std::string& field) { return field.substr(0, field.find('[')); }

void CompareValue(const std::string& field, const Json& expected, const Json& got,
                  const Tolerance& tolerance, const ToleranceContext& context,
                  std::vector<FieldComparison>* results) {
  FieldComparison row{field, ValueText(expected),          ValueText(got), "",
                      "",    FieldComparison::Verdict::kOk};
  if (expected.is_array() || got.is_array()) {
    if (!expected.is_array() || !got.is_array() || expected.size() != got.size()) {
      row.expected =
          expected.is_array() ? std::to_string(expected.size()) + " values" : row.expected;
      row.got = got.is_array() ? std::to_string(got.size()) + " values" : row.got;
      row.field = field + " (length)";
      row.tolerance = "exact";
      row.verdict = FieldComparison::Verdict::kMismatch;
      results->push_back(row);
      return;
    }
    if (expected.empty()) {
      // Two empty arrays agree: a row of its own, since there is no element to show it
      // (and `check` fails a case that compared nothing).
      row.expected = row.got = "0 values";
      row.field = field + " (length)";
      row.tolerance = "exact";
      results->push_back(row);
      return;
    }
    for (std::size_t i = 0; i < expected.size(); ++i) {
      CompareValue(field + "[" + std::to_string(i) + "]", expected[i], got[i], tolerance, context,
                   results);
    }
    return;
  }
  if (tolerance.exact || !expected.is_number() || !got.is_number()) {
    row.tolerance = "exact";
    const bool equal = expected.is_number() && got.is_number()
                           ? expected.get<double>() == got.get<double>()
                           : expected == got;
    if (!equal) row.verdict = FieldComparison::Verdict::kMismatch;
    results->push_back(row);
    return;
  }
  const double difference = std::abs(got.get<double>() - expected.get<double>());
  const double allowed =
      context.scale *
      std::max(tolerance.absolute, tolerance.relative * std::abs(expected.get<double>()));
  row.difference = FormatForReading(difference, 3);
  row.tolerance = "<= " + FormatForReading(allowed, 3) + " (" + tolerance.basis +
                  (context.scale != 1.0 ? " x" + FormatForReading(context.scale, 3) : "") + ")";
  if (!(difference <= allowed)) row.verdict = FieldComparison::Verdict::kMismatch;
  results->push_back(row);
}

}  // namespace

std::vector<FieldComparison> CompareFields(const Json& expected, const Json& got,
                                           const Json& tolerances,
                                           const ToleranceContext& context) {
  std::vector<FieldComparison> results;
  for (const auto& [field, expected_value] : expected.items()) {
    if (StartsWith(field, "_")) continue;  // diagnostics, by the reference data's convention
    if (!got.contains(field)) {
      results.push_back({field, ValueText(expected_value), "(not returned)", "", "",
                         FieldComparison::Verdict::kSkipped});
      continue;
    }
    const std::string base = BaseName(field);
    const Tolerance tolerance = tolerances.contains(base)
                                    ? ToleranceFromJson(tolerances[base], base)
                                    : DefaultTolerance(base, context);
    CompareValue(field, expected_value, got[field], tolerance, context, &results);
  }
  return results;
}

}  // namespace gearrattle::cli
