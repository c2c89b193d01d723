#include "src/lyapunov_cache.h"

#include <utility>

#include "src/cached_computation.h"
#include "src/conversion.h"

namespace gearrattle::server {

AttractorLookup ComputeLyapunovCached(SingleFlightCache* cache, const std::string& key,
                                      const core::Model& model,
                                      const core::LyapunovOptions& options,
                                      const core::CancellationToken* cancel) {
  AttractorLookup lookup;
  CachedComputation computation;
  computation.compute = [&]() -> SingleFlightCache::Computed {
    const core::LyapunovResult result = core::ComputeLyapunov(model, options, cancel);
    v1::AttractorResult message;
    ToProto(result, &message);
    return {message.SerializeAsString(), result.outcome == core::RunOutcome::kCompleted};
  };
  computation.open = [&](const std::string& bytes) { return lookup.result.ParseFromString(bytes); };
  computation.opened_cancelled = [&] {
    return lookup.result.outcome() == v1::RUN_OUTCOME_CANCELLED;
  };
  computation.cancelled_value = [] {
    core::LyapunovResult result;
    result.outcome = core::RunOutcome::kCancelled;
    result.message = "cancelled by the caller";
    v1::AttractorResult message;
    ToProto(result, &message);
    return message.SerializeAsString();
  };
  const CacheSource source = ComputeThroughCache(cache, key, computation, cancel);
  lookup.cache_hit = source.cache_hit;
  lookup.shared = source.shared;
  return lookup;
}

}  // namespace gearrattle::server
