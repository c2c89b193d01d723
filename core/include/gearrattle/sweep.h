// Parameter sweeps: 1-D or 2-D grids of steady states over any model input, on a pool
// of threads, with results that do not depend on the thread count. The grid, its checks
// and the continuation order are the SweepPlan's (sweep_plan.h).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "gearrattle/cancellation.h"
#include "gearrattle/input_error.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/sweep_plan.h"

namespace gearrattle::core {

struct SweepPoint {
  std::uint64_t index = 0;  // outer_index * inner_count + inner_index
  std::size_t inner_index = 0;
  std::size_t outer_index = 0;
  double inner_value = 0.0;
  double outer_value = 0.0;
  bool valid = true;                       // false when this point's inputs were rejected
  std::vector<FieldViolation> violations;  // why, when !valid
  SteadyStateResult result;  // orbit samples dropped unless keep_orbit_samples
};

struct SweepSummary {
  std::vector<SweepPoint> points;  // the selected points, in index order
  bool cancelled = false;
  double wall_time_s = 0.0;
};

// Invoked once per finished point, from worker threads, possibly out of index order;
// calls are serialized by the sweep.
using SweepCallback = std::function<void(const SweepPoint&)>;

// Throws InvalidInputError if the spec itself is malformed (see SweepPlan). Per-point
// resolution errors are reported in the point (valid = false).
SweepSummary RunSweep(const SweepSpec& spec, const CancellationToken* cancel = nullptr,
                      const SweepCallback& on_point = {});

// A point's answer computed directly: resolution (a rejected point is !valid) and the
// steady state. RunSweep's point solver; services solve through their cache instead.
SweepPoint SolveSweepPoint(const SweepPointInputs& inputs, const CancellationToken* cancel);

}  // namespace gearrattle::core
