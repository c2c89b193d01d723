// Internal: a run-up, the gear pair driven with its forcing frequency ramped linearly
// from the model's f0 to f1 over [0, t_end] (SimulationOptions::ramp_to_frequency_hz):
// F(t) = F_m + F_p sin(theta(t) + phi) + sum A_j sin(n_j theta(t) / q + phi_j) with
// theta(t) = 2 pi (f0 t + (f1 - f0) t^2 / (2 t_end)). The exact engine's closed forms
// assume one frequency, so a run-up is CVODE's, restarted at every contact switch as the
// CVODE propagator is (docs/rattle.md, "Run-ups").
#pragma once

#include <string>

#include "gearrattle/cancellation.h"
#include "gearrattle/model.h"
#include "gearrattle/simulate.h"
#include "propagator.h"

namespace gearrattle::core::internal {

struct RunUpOutcome {
  RunOutcome outcome = RunOutcome::kCompleted;
  std::string message;
  double t_reached_s = 0.0;
  State final_state;
  SolverStatistics statistics;
};

// Samples and contact events go to `observer` (samples at its NextSampleTime(), the
// closing one at t_end included).
RunUpOutcome IntegrateRunUp(const Model& model, const SimulationOptions& options,
                            PropagationObserver* observer, const CancellationToken* cancel);

}  // namespace gearrattle::core::internal
