#include "src/steady_cache.h"

#include <spdlog/spdlog.h>

#include "src/conversion.h"

namespace gearrattle::server {
namespace {

// A caller that joins another's computation of the same key gets that computation's
// result, cancelled if its owner cancelled. A few retries make the joiner compute on
// its own; a bound keeps a pathological stream of cancellations from looping.
constexpr int kAttempts = 3;

SingleFlightCache::Computed Compute(const core::Model& model,
                                    const core::SteadyStateOptions& options,
                                    const core::CancellationToken* cancel) {
  const core::SteadyStateResult result = core::SolveSteadyState(model, options, cancel);
  v1::SteadyStateResponse response;
  ToProto(result, &response);
  return {response.SerializeAsString(), result.converged()};
}

}  // namespace

SteadyLookup SolveSteadyStateCached(SingleFlightCache* cache, const std::string& key,
                                    const core::Model& model,
                                    const core::SteadyStateOptions& options,
                                    const core::CancellationToken* cancel) {
  SteadyLookup lookup;
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    const CachedValue value =
        cache->GetOrCompute(key, [&] { return Compute(model, options, cancel); });
    if (!lookup.result.ParseFromString(value.value)) {
      // The backends checksum their entries, so this is a bug rather than bit rot;
      // computing keeps the client served either way.
      spdlog::warn("cache entry {} does not parse; recomputing", key);
      break;
    }
    lookup.cache_hit = value.cache_hit;
    lookup.shared = value.shared;
    const bool cancelled_elsewhere = lookup.result.outcome() == v1::STEADY_OUTCOME_CANCELLED &&
                                     !core::IsCancelled(cancel) && value.shared;
    if (!cancelled_elsewhere) return lookup;
  }
  lookup.result.Clear();
  lookup.result.ParseFromString(Compute(model, options, cancel).value);
  lookup.cache_hit = false;
  lookup.shared = false;
  return lookup;
}

}  // namespace gearrattle::server
