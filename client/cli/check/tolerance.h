// How `check` compares one field: a tolerance from the reference file (a number:
// absolute; {"abs": x, "rel": y}: the larger bound; "exact"), or else the first default
// rule of the result's kind (default_tolerances.h) that matches the field. Every default
// carries the reason it is what it is; `gearrattle check --list-tolerances` prints them.
#pragma once

#include <string>
#include <vector>

#include "../cli_json.h"

namespace gearrattle::cli {

// What the scales of the defaults are, from the re-run itself.
struct ToleranceContext {
  double half_backlash_m = 0.0;          // b of the resolved model
  double natural_frequency_rad_s = 0.0;  // w_n of the resolved model
  double parameter_span = 0.0;           // |stop - start| of a continuation
  double scale = 1.0;                    // --tolerance-scale
};

// The tolerance of one value.
struct Tolerance {
  enum class Form { kExact, kBound, kNotCompared };
  Form form = Form::kExact;
  double absolute = 0.0;
  double relative = 0.0;  // of |expected|; the larger bound applies
  std::string basis;      // for the table: "1e-9 b", "10 |lambda_1| / sqrt(N)", "file", ...
};

// A default tolerance: which fields, in which rows, how, and why.
struct ToleranceRule {
  enum class Match { kName, kPrefix, kSuffix, kAny };
  // Which rows a rule is for: all; an attractor whose verdict is not periodic; a steady
  // orbit whose outcome is not_converged; a gearbox total that includes gears that did
  // not converge (included > converged).
  // metrics averaged over motion that does not repeat (metrics_basis averaged).
  enum class When { kAlways, kNotPeriodic, kNotConverged, kPartlyConverged, kAveraged };
  enum class Unit {
    kExact,
    kAbsolute,                  // factor
    kRelative,                  // factor |expected|
    kHalfBacklash,              // factor b
    kBacklashNaturalFrequency,  // factor b w_n
    kParameterSpan,             // factor |stop - start|
    kLargestOf,                 // factor x the largest magnitude among the row's `sources`
    // ln|mu_i| of the row's floquet_log_moduli, whose multiplier mu_i is good to `factor`
    // of the largest |mu|: factor (1 + |mu_max| / |mu_i|)
    kLogModulus,
    // A time average over the row's periods_averaged = N periods of an attractor that
    // does not repeat, whose error shrinks like 1/sqrt(N):
    kAveragedExponent,  // the larger of factor x exponent_uncertainty[i] (i the element, 0
                        // for a scalar) and spread x |exponents[0]| / sqrt(N)
    kAveragedFraction,  // factor / sqrt(N), for a fraction in [0, 1]
    // An average with its own standard error in the row (<field>_uncertainty, the field
    // the rule names): factor x that error
    kOwnUncertainty,
    // The stroboscopic state of a system (2N entries, q then q'): factor x the largest
    // |entry| of the same half (q or q') over the row's strobe_state and strobe_cycle, so
    // that a length is bounded in lengths and a rate in rates
    kStrobeState,
    kStrobeDisplacement,  // factor x the largest |q_i| of the row's strobe points
    kNotCompared,       // not comparable at all (the reason says why)
  };
  Match match;
  std::string pattern;
  Unit unit;
  double factor = 0.0;
  std::string reason;
  When when = When::kAlways;
  std::vector<std::string> sources = {};  // kLargestOf
  double spread = 0.0;                    // kAveragedExponent

  bool Matches(const std::string& field, const Json& expected_row) const;
  // The bound for element `element` of the field (0 for a scalar) in `expected_row`.
  Tolerance Resolve(const ToleranceContext& context, const Json& expected_row,
                    std::size_t element) const {
    return Resolve(context, expected_row, element, element, nullptr);
  }
  // The same where the field may sit in an object nested in the row (`outer`: the row
  // that holds it; `parent`: the object whose field holds the field's object, when that
  // is not the row itself, as a body holds its order lines) and in nested lists (`inner`:
  // the index in the innermost one). kLargestOf's sources are looked up in the field's
  // object, then its parent, then the row.
  Tolerance Resolve(const ToleranceContext& context, const Json& expected_row,
                    std::size_t element, std::size_t inner, const Json* outer,
                    const Json* parent = nullptr) const;
  // "1e-9 b", "3 exponent_uncertainty[i], >= 10 |lambda_1| / sqrt(N)", "exact", ...
  std::string Description() const;
  std::string FieldsDescription() const;  // "x_*", "value", "*_m", "other numbers"
};

// A tolerance given in a reference file for `field`; throws UsageError naming
// tolerances.<field> when malformed.
Tolerance ToleranceFromJson(const Json& spec, const std::string& field);

}  // namespace gearrattle::cli
