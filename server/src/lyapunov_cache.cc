#include "src/lyapunov_cache.h"

#include <utility>

#include "src/cached_computation.h"
#include "src/conversion.h"

namespace gearrattle::server {

AttractorLookup ComputeAttractorCached(SingleFlightCache* cache, const std::string& key,
                                       const AttractorSolver& solve,
                                       const core::CancellationToken* cancel) {
  AttractorLookup lookup;
  CachedComputation computation;
  computation.compute = [&]() -> SingleFlightCache::Computed {
    const v1::AttractorResult message = solve(cancel);
    return {message.SerializeAsString(), message.outcome() == v1::RUN_OUTCOME_COMPLETED};
  };
  computation.open = [&](const std::string& bytes) { return lookup.result.ParseFromString(bytes); };
  computation.opened_cancelled = [&] {
    return lookup.result.outcome() == v1::RUN_OUTCOME_CANCELLED;
  };
  computation.cancelled_value = [] {
    v1::AttractorResult message;
    message.set_outcome(v1::RUN_OUTCOME_CANCELLED);
    message.set_message("cancelled by the caller");
    return message.SerializeAsString();
  };
  const CacheSource source = ComputeThroughCache(cache, key, computation, cancel);
  lookup.cache_hit = source.cache_hit;
  lookup.shared = source.shared;
  return lookup;
}

AttractorLookup ComputeLyapunovCached(SingleFlightCache* cache, const std::string& key,
                                      const core::Model& model,
                                      const core::LyapunovOptions& options,
                                      const core::CancellationToken* cancel) {
  return ComputeAttractorCached(
      cache, key,
      [&](const core::CancellationToken* token) {
        v1::AttractorResult message;
        ToProto(core::ComputeLyapunov(model, options, token), &message);
        return message;
      },
      cancel);
}

}  // namespace gearrattle::server
