#include "src/steady_cache.h"

#include <spdlog/spdlog.h>

#include "src/conversion.h"
#include "src/metrics.h"

namespace gearrattle::server {
namespace {

// A caller that joins another's computation of the same key gets that computation's
// result, cancelled if its owner cancelled; it then calls again, which starts a new
// flight (or joins a newer one, or reads the stored value). A bound keeps a
// pathological stream of cancellations from looping; past it the caller computes on
// its own.
constexpr int kAttempts = 3;

SingleFlightCache::Computed Compute(const core::Model& model,
                                    const core::SteadyStateOptions& options,
                                    const core::CancellationToken* cancel) {
  const core::SteadyStateResult result = core::SolveSteadyState(model, options, cancel);
  v1::SteadyStateResponse response;
  ToProto(result, &response);
  return {response.SerializeAsString(), result.converged()};
}

// What core answers for a computation cancelled by its caller, for a caller whose
// cancellation ended its wait for someone else's computation.
v1::SteadyStateResponse CancelledResult() {
  core::SteadyStateResult result;
  result.outcome = core::SteadyOutcome::kCancelled;
  result.message = "cancelled by the caller";
  v1::SteadyStateResponse response;
  ToProto(result, &response);
  return response;
}

void CountServed(const SteadyLookup& lookup) {
  using Source = ServerMetrics::SteadySource;
  Metrics().SteadyServed(lookup.cache_hit ? Source::kCache
                         : lookup.shared  ? Source::kShared
                                          : Source::kComputed);
}

// SolveSteadyStateCached without the counting.
SteadyLookup Lookup(SingleFlightCache* cache, const std::string& key, const core::Model& model,
                    const core::SteadyStateOptions& options,
                    const core::CancellationToken* cancel) {
  SteadyLookup lookup;
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    const CachedValue value = cache->GetOrCompute(
        key, [&] { return Compute(model, options, cancel); }, cancel);
    if (value.cancelled) {
      // Our own cancellation, not the owner's: no retry, the request is over.
      lookup.result = CancelledResult();
      lookup.cache_hit = false;
      lookup.shared = true;
      return lookup;
    }
    if (!lookup.result.ParseFromString(value.value)) {
      // The backends checksum their entries, so this is a bug rather than bit rot;
      // computing keeps the client served either way (and replaces the entry).
      spdlog::warn("cache entry {} does not parse; recomputing", key);
      break;
    }
    lookup.cache_hit = value.cache_hit;
    lookup.shared = value.shared;
    const bool cancelled_elsewhere = lookup.result.outcome() == v1::STEADY_OUTCOME_CANCELLED &&
                                     !core::IsCancelled(cancel) && value.shared;
    if (!cancelled_elsewhere) return lookup;
  }
  // Outside single flight, but stored like any other result: a converged one is as
  // good for later callers, and it replaces an entry that did not parse.
  const SingleFlightCache::Computed computed = Compute(model, options, cancel);
  if (computed.cacheable) cache->Put(key, computed.value);
  lookup.result.Clear();
  lookup.result.ParseFromString(computed.value);
  lookup.cache_hit = false;
  lookup.shared = false;
  return lookup;
}

}  // namespace

SteadyLookup SolveSteadyStateCached(SingleFlightCache* cache, const std::string& key,
                                    const core::Model& model,
                                    const core::SteadyStateOptions& options,
                                    const core::CancellationToken* cancel) {
  SteadyLookup lookup = Lookup(cache, key, model, options, cancel);
  CountServed(lookup);
  return lookup;
}

}  // namespace gearrattle::server
