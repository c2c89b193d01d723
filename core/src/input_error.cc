#include "gearrattle/input_error.h"

#include <charconv>
#include <cmath>
#include <utility>

namespace gearrattle::core {
namespace {

std::string JoinViolations(const std::vector<FieldViolation>& violations) {
  std::string text = "invalid input: ";
  for (std::size_t i = 0; i < violations.size(); ++i) {
    if (i > 0) text += "; ";
    text += violations[i].Describe();
  }
  return text;
}

}  // namespace

std::string FormatDouble(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return ec == std::errc() ? std::string(buffer, end) : std::string("?");
}

std::string FieldViolation::Describe() const {
  if (!derived.empty()) return field + ": " + Description();
  return field + " = " + value + ": must be " + requirement;
}

std::string FieldViolation::Description() const {
  if (!derived.empty()) return derived + " = " + value + ": must be " + requirement;
  return "is " + value + "; must be " + requirement;
}

InvalidInputError::InvalidInputError(std::vector<FieldViolation> violations)
    : std::invalid_argument(JoinViolations(violations)), violations_(std::move(violations)) {}

void ViolationCollector::Add(std::string field, std::string value, std::string requirement) {
  violations_.push_back({std::move(field), std::move(value), std::move(requirement), {}});
}

void ViolationCollector::AddDerived(std::string field, std::string derived, std::string value,
                                    std::string requirement) {
  violations_.push_back(
      {std::move(field), std::move(value), std::move(requirement), std::move(derived)});
}

void ViolationCollector::Append(const std::vector<FieldViolation>& violations) {
  violations_.insert(violations_.end(), violations.begin(), violations.end());
}

bool ViolationCollector::RequireFinite(const std::string& field, double value) {
  if (std::isfinite(value)) return true;
  Add(field, FormatDouble(value), "a finite number");
  return false;
}

bool ViolationCollector::RequirePositive(const std::string& field, double value) {
  if (std::isfinite(value) && value > 0.0) return true;
  Add(field, FormatDouble(value), "finite and > 0");
  return false;
}

bool ViolationCollector::RequireNonNegative(const std::string& field, double value) {
  if (std::isfinite(value) && value >= 0.0) return true;
  Add(field, FormatDouble(value), "finite and >= 0");
  return false;
}

bool ViolationCollector::RequireInRange(const std::string& field, double value, double low,
                                        double high, bool high_inclusive) {
  const bool ok = std::isfinite(value) && value >= low &&
                  (high_inclusive ? value <= high : value < high);
  if (ok) return true;
  Add(field, FormatDouble(value),
      "in [" + FormatDouble(low) + ", " + FormatDouble(high) + (high_inclusive ? "]" : ")"));
  return false;
}

bool ViolationCollector::RequireIntInRange(const std::string& field, long long value,
                                           long long low, long long high) {
  if (value >= low && value <= high) return true;
  Add(field, std::to_string(value),
      "an integer in [" + std::to_string(low) + ", " + std::to_string(high) + "]");
  return false;
}

void ViolationCollector::ThrowIfAny() const {
  if (!violations_.empty()) throw InvalidInputError(violations_);
}

}  // namespace gearrattle::core
