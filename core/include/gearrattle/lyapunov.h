// Lyapunov exponents of the attractor a motion settles on, from the exact tangent map:
// after a transient, the Jacobian of every forcing period (closed-form arcs and
// saltations) is applied to an orthonormal frame that is re-orthonormalised each period
// (QR), and the logarithms of the stretchings are averaged. With the exponents come the
// strobe points and a verdict: periodic (with its k), quasi-periodic, chaotic, or not
// settled. This is what a steady state that does not converge points to.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "gearrattle/cancellation.h"
#include "gearrattle/input_error.h"
#include "gearrattle/model.h"
#include "gearrattle/simulate.h"
#include "gearrattle/solver_options.h"

namespace gearrattle::core {

struct LyapunovOptions {
  SolverOptions solver;
  State initial_state;         // at t = 0
  int transient_periods = 1000;  // integrated first and discarded
  int periods = 10000;           // over which the exponents are averaged
  // The last strobe points kept in the result (0: none); at most `periods`.
  int strobe_points = 0;
  // Largest k of a periodic verdict: the last 2 k strobe points must repeat with period k
  // to the steady state's tolerance for the solver (1e-17 m exact, 1e-13 m CVODE).
  int max_multiplicity = 32;

  // Records every violation (field names "model.initial_state.*", "model.solver.*" and
  // "options.*": transient_periods, periods, strobe_points, max_multiplicity).
  void CheckInto(ViolationCollector* violations) const;
};

enum class AttractorVerdict {
  kPeriodic,       // the strobe points repeat with period k (exponents < 0)
  kQuasiPeriodic,  // no repetition, largest exponent zero within its uncertainty
  kChaotic,        // largest exponent positive beyond its uncertainty
  kNotSettled,     // no repetition and a negative exponent: still converging (a long
                   // transient, or a period longer than max_multiplicity)
};
std::string_view ToString(AttractorVerdict verdict);

struct LyapunovResult {
  RunOutcome outcome = RunOutcome::kCompleted;
  std::string message;
  // lambda_1 >= lambda_2 in 1/s; their sum is the mean of ln|det| per unit time, which
  // under GSND is -(c/m) times the contact fraction (and -(c/m) under GSLD).
  std::array<double, 2> exponents{0.0, 0.0};
  // Half the difference of each exponent over the first and the second half of the
  // averaging periods: how far from converged the averages still are.
  std::array<double, 2> uncertainty{0.0, 0.0};
  AttractorVerdict verdict = AttractorVerdict::kNotSettled;
  int multiplicity = 0;           // k when periodic, else 0
  double contact_fraction = 0.0;  // of the averaging time spent with the teeth in contact
  std::vector<State> strobe_points;  // the last strobe_points, in time order
  State final_state;                 // at the end (t = (transient + periods) T)
  int periods_averaged = 0;
  SolverStatistics statistics;
  double wall_time_s = 0.0;
};

// Throws InvalidInputError for an invalid model or options.
LyapunovResult ComputeLyapunov(const Model& model, const LyapunovOptions& options,
                               const CancellationToken* cancel = nullptr);

}  // namespace gearrattle::core
