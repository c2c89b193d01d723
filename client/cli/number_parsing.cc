#include "number_parsing.h"

#include <charconv>
#include <cmath>
#include <system_error>

#include "errors.h"

namespace gearrattle::cli {
namespace {

std::string_view Trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

// from_chars rejects a leading '+', which people do type ("+0.5").
std::string_view StripPlus(std::string_view text) {
  if (text.size() > 1 && text.front() == '+' && text[1] != '-') text.remove_prefix(1);
  return text;
}

[[noreturn]] void ThrowNotA(std::string_view what, std::string_view field, std::string_view text) {
  throw UsageError(std::string(field) + ": '" + std::string(text) + "' is not " +
                   std::string(what));
}

}  // namespace

double ParseFiniteDouble(std::string_view field, std::string_view text) {
  const std::string_view number = StripPlus(Trim(text));
  double value = 0.0;
  const auto [end, error] = std::from_chars(number.data(), number.data() + number.size(), value);
  if (number.empty() || error != std::errc() || end != number.data() + number.size()) {
    ThrowNotA("a number (expected e.g. 600, -1.5, 5e-5)", field, text);
  }
  if (!std::isfinite(value)) ThrowNotA("a finite number", field, text);
  return value;
}

int ParseInt(std::string_view field, std::string_view text) {
  const std::string_view number = StripPlus(Trim(text));
  int value = 0;
  const auto [end, error] = std::from_chars(number.data(), number.data() + number.size(), value);
  if (number.empty() || error != std::errc() || end != number.data() + number.size()) {
    ThrowNotA("a whole number", field, text);
  }
  return value;
}

std::vector<double> ParseDoubleList(std::string_view field, std::string_view text) {
  std::vector<double> values;
  std::string_view rest = text;
  while (true) {
    const std::size_t comma = rest.find(',');
    const std::string_view item = Trim(rest.substr(0, comma));
    if (item.empty()) {
      throw UsageError(std::string(field) + ": empty item in the list '" + std::string(text) +
                       "' (expected e.g. 0.5,1,2)");
    }
    values.push_back(ParseFiniteDouble(field, item));
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  return values;
}

std::string FormatDouble(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

}  // namespace gearrattle::cli
