#include "src/steady_cache.h"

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

SingleFlightCache::Computed Compute(const core::Model& model,
                                    const core::SteadyStateOptions& options,
                                    const core::CancellationToken* cancel) {
  const core::SteadyStateResult result = core::SolveSteadyState(model, options, cancel);
  return {SteadyValue::Encode(result), result.converged()};
}

// What core answers for a computation cancelled by its caller, for a caller whose
// cancellation ended its wait for someone else's computation.
std::string CancelledValue() {
  core::SteadyStateResult result;
  result.outcome = core::SteadyOutcome::kCancelled;
  result.message = "cancelled by the caller";
  return SteadyValue::Encode(result);
}

// The lookup of a value, or false when it does not decode (the backends checksum their
// entries, so that is a bug rather than bit rot).
bool Open(std::string bytes, SteadyLookup* lookup) {
  std::optional<SteadyValue> value = SteadyValue::Decode(std::move(bytes));
  if (!value || !value->ParseResult(&lookup->result)) return false;
  lookup->value = std::move(*value);
  return true;
}

// SolveSteadyStateCached without the counting.
SteadyLookup Lookup(SingleFlightCache* cache, const std::string& key, const core::Model& model,
                    const core::SteadyStateOptions& options,
                    const core::CancellationToken* cancel) {
  SteadyLookup lookup;
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    CachedValue value = cache->GetOrCompute(
        key, [&] { return Compute(model, options, cancel); }, cancel);
    if (value.cancelled) {
      // Our own cancellation, not the owner's: no retry, the request is over.
      Open(CancelledValue(), &lookup);
      lookup.shared = true;
      return lookup;
    }
    if (!Open(std::move(value.value), &lookup)) {
      // Computing keeps the client served either way (and replaces the entry).
      spdlog::warn("cache entry {} does not decode; recomputing", key);
      break;
    }
    lookup.cache_hit = value.cache_hit;
    lookup.shared = value.shared;
    const bool cancelled_elsewhere = lookup.result.outcome() == v1::STEADY_OUTCOME_CANCELLED &&
                                     !core::IsCancelled(cancel) && value.shared;
    if (!cancelled_elsewhere) return lookup;
  }
  // Outside single flight, but stored like any other result: a converged one is as
  // good for later callers, and it replaces an entry that did not decode.
  SingleFlightCache::Computed computed = Compute(model, options, cancel);
  if (computed.cacheable) cache->Put(key, computed.value);
  lookup = SteadyLookup{};
  Open(std::move(computed.value), &lookup);
  return lookup;
}

}  // namespace

SteadyLookup SolveSteadyStateCached(SingleFlightCache* cache, const std::string& key,
                                    const core::Model& model,
                                    const core::SteadyStateOptions& options,
                                    const core::CancellationToken* cancel,
                                    ServerMetrics* metrics) {
  SteadyLookup lookup = Lookup(cache, key, model, options, cancel);
  using Source = ServerMetrics::SteadySource;
  metrics->SteadyServed(lookup.cache_hit ? Source::kCache
                        : lookup.shared  ? Source::kShared
                                         : Source::kComputed);
  return lookup;
}

}  // namespace gearrattle::server
