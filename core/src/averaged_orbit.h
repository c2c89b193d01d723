// Internal: the metrics of motion that does not repeat, averaged over many forcing
// periods by batch means (docs/rattle.md, "Averaged metrics"): the periods are walked in
// equal batches, each batch's metrics accumulated as one orbit's (OrbitObserver), and the
// batches combined: exactly for what is a time average (rates, fractions, powers, the
// impact energy rate, the RMS of x and a and of the impact velocities, the extrema),
// with each rattle metric's standard error from its spread over the batches.
#pragma once

#include <vector>

#include "gearrattle/cancellation.h"
#include "gearrattle/orbit_metrics.h"
#include "propagator.h"

namespace gearrattle::core::internal {

// Batches a run is split into: enough for the spread to estimate the error (19 degrees
// of freedom), few enough that each batch spans many periods.
inline constexpr int kAveragingBatches = 20;
// Orbit samples per period for the RMS of x and a over the averaged periods: the
// statistical error of a few hundred periods dwarfs the rule's.
inline constexpr int kAveragingSamplesPerPeriod = 64;

struct AveragedOrbit {
  OrbitMetrics metrics;
  MetricsUncertainty uncertainty;
  int periods = 0;
};

// The batches' metrics combined (each batch the same duration).
AveragedOrbit CombineBatches(const std::vector<OrbitMetrics>& batches);

// Walks kAveragingBatches batches of batch_periods periods from `phase_state` (advanced
// to their end) and combines them.
RunOutcome AverageOrbit(const Model& model, Propagator* propagator, int batch_periods,
                        int samples_per_period, PhaseState* phase_state,
                        const CancellationToken* cancel, AveragedOrbit* out);

}  // namespace gearrattle::core::internal
