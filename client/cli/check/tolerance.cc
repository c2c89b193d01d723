#include "tolerance.h"

#include <algorithm>
#include <cmath>

#include "../errors.h"
#include "../number_parsing.h"
#include "../text_table.h"

namespace gearrattle::cli {
namespace {

// The largest magnitude of the numbers in `value` (nested lists included), 0 for none.
double LargestMagnitude(const Json& value) {
  if (value.is_number()) return std::abs(value.get<double>());
  double largest = 0.0;
  if (value.is_array()) {
    for (const Json& item : value) largest = std::max(largest, LargestMagnitude(item));
  }
  return largest;
}

std::string Number(double value) { return FormatForReading(value, 3); }

bool AppliesTo(ToleranceRule::When when, const Json& row) {
  using When = ToleranceRule::When;
  switch (when) {
    case When::kAlways: return true;
    case When::kNotPeriodic: {
      const auto verdict = row.find("verdict");
      return verdict != row.end() && *verdict != "periodic";
    }
    case When::kNotConverged: {
      const auto outcome = row.find("outcome");
      return outcome != row.end() && *outcome == "not_converged";
    }
    case When::kAveraged: {
      const auto basis = row.find("metrics_basis");
      return basis != row.end() && *basis == "averaged";
    }
    case When::kPartlyConverged: {
      const auto included = row.find("included");
      const auto converged = row.find("converged");
      return included != row.end() && converged != row.end() && included->is_number() &&
             converged->is_number() && included->get<double>() > converged->get<double>();
    }
  }
  return false;
}

// |lambda_1| of an attractor's row: its exponents[0], or lyapunov_max (its copy) in a
// row written without the exponents; 0 for neither.
double LargestExponent(const Json& row) {
  const Json& exponents = row.value("exponents", Json());
  if (exponents.is_array() && !exponents.empty() && exponents[0].is_number()) {
    return std::abs(exponents[0].get<double>());
  }
  const Json& largest = row.value("lyapunov_max", Json());
  return largest.is_number() ? std::abs(largest.get<double>()) : 0.0;
}

// sqrt(N) of the row's periods_averaged = N; infinite (no bound from it) without one.
double RootPeriods(const Json& row) {
  const Json& periods = row.value("periods_averaged", Json());
  if (!periods.is_number() || !(periods.get<double>() > 0.0)) return INFINITY;
  return std::sqrt(periods.get<double>());
}

// The 2N of a row's system states: the size of its strobe_state (a steady orbit) or of
// its final_state (an attractor); 0 for neither.
std::size_t StateSize(const Json& row) {
  for (const char* key : {"strobe_state", "final_state"}) {
    const Json& state = row.value(key, Json());
    if (state.is_array() && state.size() >= 2) return state.size();
  }
  return 0;
}

// The largest |entry| of one half (q: velocities false; q': true) of the 2N-entry states
// of a row (strobe_state and the rows of strobe_cycle, or final_state and the rows of
// strobe_states); 0 for none.
double StrobeHalfScale(const Json& row, bool velocities) {
  const std::size_t n = StateSize(row) / 2;
  if (n == 0) return 0.0;
  double largest = 0.0;
  auto scan = [&](const Json& entries) {
    if (!entries.is_array() || entries.size() != 2 * n) return;
    for (std::size_t i = velocities ? n : 0; i < (velocities ? 2 * n : n); ++i) {
      if (entries[i].is_number()) largest = std::max(largest, std::abs(entries[i].get<double>()));
    }
  };
  for (const char* key : {"strobe_state", "final_state"}) scan(row.value(key, Json()));
  for (const char* key : {"strobe_cycle", "strobe_states"}) {
    const Json& rows = row.value(key, Json());
    if (rows.is_array()) {
      for (const Json& entries : rows) scan(entries);
    }
  }
  return largest;
}

}  // namespace

bool ToleranceRule::Matches(const std::string& field, const Json& expected_row) const {
  if (!AppliesTo(when, expected_row)) return false;
  switch (match) {
    case Match::kName: return field == pattern;
    case Match::kPrefix: return field.rfind(pattern, 0) == 0;
    case Match::kSuffix:
      return field.size() >= pattern.size() &&
             field.compare(field.size() - pattern.size(), pattern.size(), pattern) == 0;
    case Match::kAny: return true;
  }
  return false;
}

Tolerance ToleranceRule::Resolve(const ToleranceContext& context, const Json& expected_row,
                                 std::size_t element, std::size_t inner,
                                 const Json* outer, const Json* parent) const {
  const std::string basis = Description();
  switch (unit) {
    case Unit::kExact: return {Tolerance::Form::kExact, 0.0, 0.0, "exact"};
    case Unit::kNotCompared: return {Tolerance::Form::kNotCompared, 0.0, 0.0, reason};
    case Unit::kAbsolute: return {Tolerance::Form::kBound, factor, 0.0, basis};
    case Unit::kRelative: return {Tolerance::Form::kBound, 0.0, factor, basis};
    case Unit::kHalfBacklash:
      return {Tolerance::Form::kBound, factor * context.half_backlash_m, 0.0, basis};
    case Unit::kBacklashNaturalFrequency:
      return {Tolerance::Form::kBound,
              factor * context.half_backlash_m * context.natural_frequency_rad_s, 0.0, basis};
    case Unit::kParameterSpan:
      return {Tolerance::Form::kBound, factor * context.parameter_span, 0.0, basis};
    case Unit::kAveragedExponent: {
      const Json& uncertainties = expected_row.value("exponent_uncertainty", Json());
      const Json& uncertainty =
          uncertainties.is_array() && element < uncertainties.size() ? uncertainties[element]
                                                                     : uncertainties;
      const double own =
          factor * (uncertainty.is_number() ? std::abs(uncertainty.get<double>()) : 0.0);
      const double averaging = spread * LargestExponent(expected_row) / RootPeriods(expected_row);
      return {Tolerance::Form::kBound, std::max(own, averaging), 0.0, basis};
    }
    case Unit::kAveragedFraction:
      return {Tolerance::Form::kBound, factor / RootPeriods(expected_row), 0.0, basis};
    case Unit::kOwnUncertainty: {
      const Json& error = expected_row.value(pattern + "_uncertainty", Json());
      return {Tolerance::Form::kBound, error.is_number() ? factor * error.get<double>() : 0.0,
              0.0, basis};
    }
    case Unit::kLogModulus: {
      const Json moduli = expected_row.value("floquet_log_moduli", Json());
      if (!moduli.is_array() || element >= moduli.size() || !moduli[element].is_number()) {
        return {Tolerance::Form::kBound, factor, 0.0, basis};
      }
      double largest = moduli[element].get<double>();
      for (const Json& modulus : moduli) {
        if (modulus.is_number()) largest = std::max(largest, modulus.get<double>());
      }
      const double ratio = std::exp(largest - moduli[element].get<double>());  // |mu_max| / |mu_i|
      return {Tolerance::Form::kBound, factor * (1.0 + ratio), 0.0, basis};
    }
    case Unit::kLargestOf: {
      double largest = 0.0;
      for (const std::string& name : sources) {
        const Json* holder = &expected_row;
        if (!holder->contains(name) && parent != nullptr && parent->contains(name)) holder = parent;
        if (!holder->contains(name) && outer != nullptr) holder = outer;
        largest = std::max(largest, LargestMagnitude(holder->value(name, Json())));
      }
      return {Tolerance::Form::kBound, factor * largest, 0.0, basis};
    }
    case Unit::kStrobeState: {
      const std::size_t n = StateSize(expected_row) / 2;
      return {Tolerance::Form::kBound, factor * StrobeHalfScale(expected_row, n > 0 && inner % (2 * n) >= n),
              0.0, basis};
    }
    case Unit::kStrobeDisplacement:
      return {Tolerance::Form::kBound, factor * StrobeHalfScale(outer != nullptr ? *outer : expected_row, false),
              0.0, basis};
  }
  return {};
}

std::string ToleranceRule::Description() const {
  const std::string f = Number(factor);
  switch (unit) {
    case Unit::kExact: return "exact";
    case Unit::kNotCompared: return "not compared";
    case Unit::kAbsolute: return f + " abs";
    case Unit::kRelative: return f + " rel";
    case Unit::kHalfBacklash: return f + " b";
    case Unit::kBacklashNaturalFrequency: return f + " b w_n";
    case Unit::kParameterSpan: return f + " |B - A|";
    case Unit::kAveragedExponent:
      return f + " exponent_uncertainty[i], >= " + Number(spread) + " |lambda_1| / sqrt(N)";
    case Unit::kAveragedFraction: return f + " / sqrt(N)";
    case Unit::kOwnUncertainty: return f + " " + pattern + "_uncertainty";
    case Unit::kLogModulus: return f + " (1 + |mu_max| / |mu_i|)";
    case Unit::kStrobeState: return f + " max|q_i| (q), max|q'_i| (q') of the strobe points";
    case Unit::kStrobeDisplacement: return f + " max|q_i| of the strobe points";
    case Unit::kLargestOf: {
      std::string names;
      for (const std::string& name : sources) names += (names.empty() ? "" : ", ") + name;
      return f + " max|" + names + "|";
    }
  }
  return "";
}

std::string ToleranceRule::FieldsDescription() const {
  std::string fields;
  switch (match) {
    case Match::kName: fields = pattern; break;
    case Match::kPrefix: fields = pattern + "*"; break;
    case Match::kSuffix: fields = "*" + pattern; break;
    case Match::kAny:
      fields = unit == Unit::kNotCompared ? "every other field" : "other numbers";
      break;
  }
  switch (when) {
    case When::kAlways: return fields;
    case When::kNotPeriodic: return fields + " (verdict not periodic)";
    case When::kNotConverged: return fields + " (outcome not_converged)";
    case When::kPartlyConverged: return fields + " (some gears not converged)";
    case When::kAveraged: return fields + " (metrics averaged)";
  }
  return fields;
}

Tolerance ToleranceFromJson(const Json& spec, const std::string& field) {
  const std::string where = "tolerances." + field;
  if (spec.is_string() && spec.get<std::string>() == "exact") {
    return {Tolerance::Form::kExact, 0.0, 0.0, "exact"};
  }
  if (spec.is_number() && spec.get<double>() >= 0.0) {
    return {Tolerance::Form::kBound, spec.get<double>(), 0.0, "file"};
  }
  if (spec.is_object()) {
    Tolerance tolerance{Tolerance::Form::kBound, 0.0, 0.0, "file"};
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

}  // namespace gearrattle::cli
