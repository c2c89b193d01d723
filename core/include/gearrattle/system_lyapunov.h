// The Lyapunov spectrum of a coupled system's attractor (all 2N exponents), from the exact
// tangent map as for the gear pair (gearrattle/lyapunov.h): after a transient, each forcing
// period's state-transition matrix (closed-form arcs and saltations) is applied to an
// orthonormal 2N-frame that is re-orthonormalised each period (QR), and the logarithms of
// R's diagonal are averaged. The verdict follows the gear pair's rule.
#pragma once

#include <string>
#include <vector>

#include "gearrattle/cancellation.h"
#include "gearrattle/input_error.h"
#include "gearrattle/lyapunov.h"
#include "gearrattle/solver_options.h"
#include "gearrattle/system.h"

namespace gearrattle::core {

struct SystemLyapunovOptions {
  SolverOptions solver;
  std::vector<double> initial_q;  // N entries at t = 0 (empty: zero)
  std::vector<double> initial_v;
  int transient_periods = 1000;
  int periods = 10000;
  // Largest k of a periodic verdict (the last 2k strobe states repeat with period k to
  // the steady state's default tolerance).
  int max_multiplicity = 32;
  // The last this many strobe states (q then q') kept for drawing (0 <= it <= periods).
  int strobe_points = 0;
  // Records every violation ("system.initial_state.q", "options.periods", ...), given N.
  void CheckInto(ViolationCollector* violations, int coordinates) const;
};

struct SystemLyapunovResult {
  RunOutcome outcome = RunOutcome::kCompleted;
  std::string message;
  // lambda_1 >= ... >= lambda_2N in 1/s; their sum is the mean rate of ln|det|, i.e.
  // -(1/D) int trace(M^-1 C(t)) dt with the elements' damping while in contact.
  std::vector<double> exponents;
  // Half the difference of each exponent over the first and the second half.
  std::vector<double> uncertainty;
  AttractorVerdict verdict = AttractorVerdict::kNotSettled;
  int multiplicity = 0;  // k when periodic
  std::vector<double> final_state;  // q then q' at the end
  std::vector<std::vector<double>> strobe_states;  // the last strobe_points, in time order
  int periods_averaged = 0;
  SolverStatistics statistics;
  double wall_time_s = 0.0;
};

// Throws InvalidInputError for an invalid system or options.
SystemLyapunovResult ComputeSystemLyapunov(const SystemModel& system,
                                           const SystemLyapunovOptions& options,
                                           const CancellationToken* cancel = nullptr);

}  // namespace gearrattle::core
