// Bad input is reported by throwing InvalidInputError at the API entry points.
// It carries one FieldViolation per offending field so that the service can turn
// it into a google.rpc.BadRequest without parsing messages.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace gearrattle::core {

struct FieldViolation {
  std::string field;        // e.g. "gear_pair.mesh_stiffness_n_per_m"
  std::string value;        // the rejected value, as text
  std::string requirement;  // the allowed range, e.g. "finite and > 0"
  std::string Describe() const;  // "field = value: must be requirement"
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

  bool empty() const { return violations_.empty(); }
  const std::vector<FieldViolation>& violations() const { return violations_; }
  // Throws InvalidInputError if anything was collected.
  void ThrowIfAny() const;

 private:
  std::vector<FieldViolation> violations_;
};

std::string FormatDouble(double value);  // shortest round-trip text, "nan", "inf"

}  // namespace gearrattle::core
