#include "comparison.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "../number_parsing.h"
#include "../text_table.h"

namespace gearrattle::cli {
namespace {

using Verdict = FieldComparison::Verdict;

std::string ValueText(const Json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_float()) return FormatDouble(value.get<double>());
  return value.dump();
}

// A value as a table cell where it is not compared: an object or a list by its size.
std::string BriefText(const Json& value) {
  if (value.is_object()) return "{" + std::to_string(value.size()) + " fields}";
  if (value.is_array()) return std::to_string(value.size()) + " values";
  return ValueText(value);
}

// The tolerance of one field of one row: the file's, else the first matching default.
class FieldTolerance {
 public:
  // `outer`: the row holding `expected_row` when that is an object nested in it;
  // `parent`: the object holding it, when that is not the row.
  FieldTolerance(const std::string& field, const Json& expected_row, const ComparisonRules& rules,
                 const Json* outer = nullptr, const Json* parent = nullptr)
      : expected_row_(expected_row), outer_(outer), parent_(parent), rules_(rules) {
    if (rules.overrides.contains(field)) {
      fixed_ = ToleranceFromJson(rules.overrides[field], field);
      return;
    }
    if (rules.defaults == nullptr) return;
    // When a rule applies (outcome not converged, ...) is the row's, not a nested object's.
    const Json& row = outer != nullptr ? *outer : expected_row;
    for (const ToleranceRule& rule : *rules.defaults) {
      if (rule.Matches(field, row)) {
        rule_ = &rule;
        return;
      }
    }
  }

  // For element `element` of the field (0 for a scalar), `inner` of its innermost list.
  Tolerance At(std::size_t element, std::size_t inner) const {
    if (fixed_) return *fixed_;
    if (rule_ == nullptr) return {Tolerance::Form::kExact, 0.0, 0.0, "exact"};
    Tolerance tolerance = rule_->Resolve(rules_.context, expected_row_, element, inner, outer_, parent_);
    if (rules_.widening != 1.0 && tolerance.form == Tolerance::Form::kBound) {
      tolerance.absolute *= rules_.widening;
      tolerance.relative *= rules_.widening;
      tolerance.basis += " x" + FormatForReading(rules_.widening, 3) + " at an event";
    }
    return tolerance;
  }

  bool NotComparable() const {
    return !fixed_ && rule_ != nullptr && rule_->unit == ToleranceRule::Unit::kNotCompared;
  }

 private:
  const Json& expected_row_;
  const Json* outer_;
  const Json* parent_;
  const ComparisonRules& rules_;
  std::optional<Tolerance> fixed_;
  const ToleranceRule* rule_ = nullptr;
};

FieldComparison LengthMismatch(const std::string& field, const Json& expected, const Json& got) {
  FieldComparison row{field + " (length)", ValueText(expected), ValueText(got), "", "exact",
                      Verdict::kMismatch};
  if (expected.is_array()) row.expected = std::to_string(expected.size()) + " values";
  if (got.is_array()) row.got = std::to_string(got.size()) + " values";
  return row;
}

void CompareNumber(FieldComparison row, double expected, double got, const Tolerance& tolerance,
                   double scale, std::vector<FieldComparison>* results) {
  const double difference = std::abs(got - expected);
  const double allowed =
      scale * std::max(tolerance.absolute, tolerance.relative * std::abs(expected));
  row.difference = FormatForReading(difference, 3);
  row.tolerance = "<= " + FormatForReading(allowed, 3) + " (" + tolerance.basis +
                  (scale != 1.0 ? " x" + FormatForReading(scale, 3) : "") + ")";
  if (!(difference <= allowed)) row.verdict = Verdict::kMismatch;
  results->push_back(row);
}

void CompareObject(const std::string& name, const Json& expected, const Json& got,
                   const ComparisonRules& rules, const Json* outer, const Json* parent,
                   std::vector<FieldComparison>* results);

// `element`: the index in the field's top-level array, once inside it; `inner`: the
// index in the innermost array. `rules` and `holder` are the row's, for an object nested
// in the value (a coordinate of a system), which is compared field by field; `container`:
// the object whose field this is (the parent of such a nested object).
void CompareValue(const std::string& field, const Json& expected, const Json& got,
                  const FieldTolerance& tolerance, std::optional<std::size_t> element,
                  std::size_t inner, const ComparisonRules& rules, const Json& holder,
                  const Json& container, std::vector<FieldComparison>* results) {
  const double scale = rules.context.scale;
  if (expected.is_object() && got.is_object()) {
    CompareObject(field + ".", expected, got, rules, &holder, &holder == &container ? nullptr : &container,
                  results);
    return;
  }
  if (expected.is_array() || got.is_array()) {
    if (!expected.is_array() || !got.is_array() || expected.size() != got.size()) {
      results->push_back(LengthMismatch(field, expected, got));
      return;
    }
    if (expected.empty()) {
      // Two empty arrays agree: a row of its own, since there is no element to show it
      // (and `check` fails a case that compared nothing).
      results->push_back({field + " (length)", "0 values", "0 values", "", "exact", Verdict::kOk});
      return;
    }
    for (std::size_t i = 0; i < expected.size(); ++i) {
      CompareValue(field + "[" + std::to_string(i) + "]", expected[i], got[i], tolerance,
                   element.value_or(i), i, rules, holder, container, results);
    }
    return;
  }
  const Tolerance at = tolerance.At(element.value_or(0), inner);
  FieldComparison row{field, ValueText(expected), ValueText(got), "", "exact", Verdict::kOk};
  if (at.form == Tolerance::Form::kBound && expected.is_number() && got.is_number()) {
    CompareNumber(row, expected.get<double>(), got.get<double>(), at, scale, results);
    return;
  }
  const bool equal = expected.is_number() && got.is_number()
                         ? expected.get<double>() == got.get<double>()
                         : expected == got;
  if (!equal) row.verdict = Verdict::kMismatch;
  results->push_back(row);
}

// Every field of `expected` with the same field of `got`, each named `prefix` + field;
// `outer`: the row holding `expected` when it is a nested object (whose fields take the
// rules by their own names, with that row's scales; `parent`: the object holding
// `expected`, when that is not the row).
void CompareObject(const std::string& prefix, const Json& expected, const Json& got,
                   const ComparisonRules& rules, const Json* outer, const Json* parent,
                   std::vector<FieldComparison>* results) {
  for (const auto& [field, expected_value] : expected.items()) {
    if (field.rfind('_', 0) == 0) continue;  // diagnostics, by the reference data's convention
    const std::string name = prefix + field;
    if (!got.contains(field)) {
      // A nested object that lost a field is another result; a row's field that the
      // server does not return is skipped (an older server, a reference written by hand).
      results->push_back({name, ValueText(expected_value), "(not returned)", "", "",
                          outer != nullptr ? Verdict::kMismatch : Verdict::kSkipped});
      continue;
    }
    const FieldTolerance tolerance(field, expected, rules, outer, parent);
    if (tolerance.NotComparable()) {
      results->push_back({name, BriefText(expected_value), BriefText(got[field]), "",
                          "not compared (check --list-tolerances)", Verdict::kNotComparable});
      continue;
    }
    CompareValue(name, expected_value, got[field], tolerance, std::nullopt, 0, rules,
                 outer != nullptr ? *outer : expected, expected, results);
  }
}

}  // namespace

std::vector<FieldComparison> CompareFields(const Json& expected, const Json& got,
                                           const ComparisonRules& rules,
                                           const std::string& prefix) {
  std::vector<FieldComparison> results;
  CompareObject(prefix, expected, got, rules, nullptr, nullptr, &results);
  return results;
}

std::vector<FieldComparison> CompareRows(
    const Json& expected_rows, const Json& got_rows, const std::string& noun,
    const std::function<ComparisonRules(const Json& expected_row)>& rules_for) {
  std::vector<FieldComparison> results;
  const std::size_t common = std::min(expected_rows.size(), got_rows.size());
  for (std::size_t i = 0; i < common; ++i) {
    const std::string prefix = noun + "[" + std::to_string(i) + "].";
    for (FieldComparison& row :
         CompareFields(expected_rows[i], got_rows[i], rules_for(expected_rows[i]), prefix)) {
      results.push_back(std::move(row));
    }
  }
  if (expected_rows.size() != got_rows.size()) {
    results.push_back({noun + "[" + std::to_string(common) + "] (count)",
                       std::to_string(expected_rows.size()) + " " + noun + "s",
                       std::to_string(got_rows.size()) + " " + noun + "s", "", "exact",
                       Verdict::kMismatch});
  }
  return results;
}

}  // namespace gearrattle::cli
