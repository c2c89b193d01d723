#include "src/cached_computation.h"

#include <spdlog/spdlog.h>

#include <utility>

namespace gearrattle::server {
namespace {

// A caller that joins another's computation of the same key gets that computation's
// result, cancelled if its owner cancelled; it then calls again, which starts a new
// flight (or joins a newer one, or reads the stored value). A bound keeps a
// pathological stream of cancellations from looping; past it the caller computes on
// its own.
constexpr int kAttempts = 3;

}  // namespace

CacheSource ComputeThroughCache(SingleFlightCache* cache, const std::string& key,
                                const CachedComputation& computation,
                                const core::CancellationToken* cancel) {
  CacheSource source;
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    CachedValue value = cache->GetOrCompute(key, computation.compute, cancel);
    if (value.cancelled) {
      // Our own cancellation, not the owner's: no retry, the request is over.
      computation.open(computation.cancelled_value());
      return {false, true};
    }
    if (!computation.open(std::move(value.value))) {
      // The backends checksum their entries, so this is a bug rather than bit rot;
      // computing keeps the client served either way (and replaces the entry).
      spdlog::warn("cache entry {} does not decode; recomputing", key);
      break;
    }
    source = {value.cache_hit, value.shared};
    const bool cancelled_elsewhere =
        computation.opened_cancelled() && !core::IsCancelled(cancel) && value.shared;
    if (!cancelled_elsewhere) return source;
  }
  // Outside single flight, but stored like any other result: a good one is as good for
  // later callers, and it replaces an entry that did not decode.
  SingleFlightCache::Computed computed = computation.compute();
  if (computed.cacheable) cache->Put(key, computed.value);
  computation.open(std::move(computed.value));
  return {};
}

}  // namespace gearrattle::server
