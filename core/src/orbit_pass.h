// Internal: one steady orbit walked once more for its metrics, samples, events and
// monodromy: k periods from a strobe state at t = 0 (times measured from there). Steady
// states, shooting and continuation all end with it.
#pragma once

#include <vector>

#include "gearrattle/cancellation.h"
#include "gearrattle/steady_state.h"
#include "propagator.h"

namespace gearrattle::core::internal {

// What a walk of the orbit computes beside its metrics.
struct OrbitWalk {
  int samples_per_period = 2048;
  bool keep_samples = false;
  bool with_floquet = true;
  bool with_envelopes = false;  // OrbitContents::with_envelopes
};

// Fills result->metrics, orbit, orbit_events and floquet (the latter when
// walk.with_floquet) from k periods starting at `phase_state` (advanced to their end), and
// appends the state at the end of each period to `cycle` when given. Returns the outcome
// of the propagation; on anything but kCompleted the result is left partial and
// result->message says why.
RunOutcome WalkOrbit(const Model& model, Propagator* propagator, int k, const OrbitWalk& walk,
                     PhaseState* phase_state, SteadyStateResult* result,
                     const CancellationToken* cancel, std::vector<State>* cycle = nullptr);

}  // namespace gearrattle::core::internal
