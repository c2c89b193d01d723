// Bad input is reported by throwing InvalidInputError at the API entry points.
// It carries one FieldViolation per offending field so that the service can turn
// it into a google.rpc.BadRequest without parsing messages.
//
// Field names are the paths of the inputs in the requests of the public API
// (gearrattle.v1): "model.gear_pair.module_mm", "options.max_periods", "t_end_s",
// "inner.values[3]". A service reports them as they are; a library user reads them as
// the names of the corresponding struct members.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace gearrattle::core {

struct FieldViolation {
  std::string field;        // the input responsible, e.g. "model.gear_pair.module_mm"
  std::string value;        // the rejected value, as text
  std::string requirement;  // the allowed range, e.g. "finite and > 0"
  // When the rule is about a quantity derived from the input (the ratio w / w_n of the
  // frequency, say), that quantity; `value` is then the derived value.
  std::string derived;
  // "field = value: must be requirement", or "field: derived = value: must be ...".
  std::string Describe() const;
  // The same without the field: what a BadRequest's description holds.
  std::string Description() const;
};

class InvalidInputError : public std::invalid_argument {
 public:
  explicit InvalidInputError(std::vector<FieldViolation> violations);
  const std::vector<FieldViolation>& violations() const { return violations_; }

 private:
  std::vector<FieldViolation> violations_;
};

// Collects violations while a struct is checked, then throws them all at once.
class ViolationCollector {
 public:
  // Each check records a violation and returns false when the value is out of range.
  bool RequireFinite(const std::string& field, double value);
  bool RequirePositive(const std::string& field, double value);       // finite, > 0
  bool RequireNonNegative(const std::string& field, double value);    // finite, >= 0
  bool RequireInRange(const std::string& field, double value, double low,
                      double high, bool high_inclusive);  // finite, low <= value < or <= high
  bool RequireIntInRange(const std::string& field, long long value, long long low,
                         long long high);
  void Add(std::string field, std::string value, std::string requirement);
  void AddDerived(std::string field, std::string derived, std::string value,
                  std::string requirement);
  void Append(const std::vector<FieldViolation>& violations);

  bool empty() const { return violations_.empty(); }
  const std::vector<FieldViolation>& violations() const { return violations_; }
  // Throws InvalidInputError if anything was collected.
  void ThrowIfAny() const;

 private:
  std::vector<FieldViolation> violations_;
};

std::string FormatDouble(double value);  // shortest round-trip text, "nan", "inf"

}  // namespace gearrattle::core
