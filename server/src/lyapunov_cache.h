// Lyapunov exponents through the single-flight cache, shared by Lyapunov and
// Bifurcation (whose values are keyed with the state carried to them, so that a cached
// value is exactly what the diagram would compute). The stored value is a serialized
// v1::AttractorResult; only completed computations are stored.
#pragma once

#include <functional>
#include <string>

#include "cache/single_flight.h"
#include "gearrattle/cancellation.h"
#include "gearrattle/lyapunov.h"
#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::server {

struct AttractorLookup {
  v1::AttractorResult result;
  bool cache_hit = false;
  bool shared = false;
};

// Any computation whose answer is an AttractorResult (a gear pair's exponents, a
// system's): stored when its outcome is COMPLETED.
using AttractorSolver = std::function<v1::AttractorResult(const core::CancellationToken*)>;
AttractorLookup ComputeAttractorCached(SingleFlightCache* cache, const std::string& key,
                                       const AttractorSolver& solve,
                                       const core::CancellationToken* cancel);

AttractorLookup ComputeLyapunovCached(SingleFlightCache* cache, const std::string& key,
                                      const core::Model& model,
                                      const core::LyapunovOptions& options,
                                      const core::CancellationToken* cancel);

}  // namespace gearrattle::server
