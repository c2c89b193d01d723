// Field-by-field comparison of a steady result with its reference, with a stated
// tolerance per field. Defaults, when the reference gives none:
//   exact   status, outcome, converged, periods_to_converge, multiplicity, entries_*,
//           and every string or boolean;
//   1e-9 b  x fields (x_max_m, x_min_m, x_rms_m, strobe_x_m, strobe_cycle_x_m): the
//           reference data agree with an independent integrator to ~1e-11 b, so 1e-9 b
//           leaves room for another root finder and summation order, not for a bug;
//   1e-9 b w_n  velocities (strobe_v_m_s, impact velocities): the x tolerance over the
//           fastest time scale 1/w_n;
//   1e-6 relative  accelerations and peak forces: a is k x / m with k x ~ 1e4 times the
//           difference of nearly equal terms near the switches, so it loses ~4 digits;
//   1e-9 absolute  time fractions; 1e-9 relative anything else numeric.
// A tolerance in the file is a number (absolute), {"abs": x, "rel": y} or "exact".
// --tolerance-scale multiplies every numeric tolerance (never an exact one).
#pragma once

#include <string>
#include <vector>

#include "../cli_json.h"

namespace gearrattle::cli {

struct ToleranceContext {
  double half_backlash_m;          // b of the resolved model
  double natural_frequency_rad_s;  // w_n of the resolved model
  double scale = 1.0;              // --tolerance-scale
};

struct FieldComparison {
  enum class Verdict { kOk, kMismatch, kSkipped };
  std::string field;  // "x_max_m", "strobe_cycle_x_m[0]", ...
  std::string expected;
  std::string got;
  std::string difference;  // |got - expected| for numbers, empty otherwise
  std::string tolerance;   // "exact", "<= 6.8e-14 (1e-9 b)", ...
  Verdict verdict;
};

// Compares every field of `expected` with the same field of `got`. A field that `got`
// lacks is kSkipped (the reference may hold diagnostics this server does not compute);
// throws UsageError for a malformed tolerance.
std::vector<FieldComparison> CompareFields(const Json& expected, const Json& got,
                                           const Json& tolerances, const ToleranceContext& context);

}  // namespace gearrattle::cli
