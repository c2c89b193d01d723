#include "src/steady_cache.h"

#include <utility>

#include "src/cached_computation.h"

namespace gearrattle::server {
namespace {

// What core answers for a computation cancelled by its caller.
std::string CancelledValue() {
  core::SteadyStateResult result;
  result.outcome = core::SteadyOutcome::kCancelled;
  result.message = "cancelled by the caller";
  return SteadyValue::Encode(result);
}

}  // namespace

SteadyLookup SolveThroughCache(SingleFlightCache* cache, const std::string& key,
                               const SteadySolver& solve, const core::CancellationToken* cancel,
                               ServerMetrics* metrics) {
  SteadyLookup lookup;
  CachedComputation computation;
  computation.compute = [&]() -> SingleFlightCache::Computed {
    const core::SteadyStateResult result = solve(cancel);
    // Motion that did not repeat is stored too: its averaged metrics are as
    // deterministic as an orbit's, and cost more periods.
    const bool store = result.converged() || result.outcome == core::SteadyOutcome::kNotConverged;
    return {SteadyValue::Encode(result), store};
  };
  computation.open = [&](std::string bytes) {
    std::optional<SteadyValue> value = SteadyValue::Decode(std::move(bytes));
    lookup.result.Clear();
    if (!value || !value->ParseResult(&lookup.result)) return false;
    lookup.value = std::move(*value);
    return true;
  };
  computation.opened_cancelled = [&] {
    return lookup.result.outcome() == v1::STEADY_OUTCOME_CANCELLED;
  };
  computation.cancelled_value = CancelledValue;
  const CacheSource source = ComputeThroughCache(cache, key, computation, cancel);
  lookup.cache_hit = source.cache_hit;
  lookup.shared = source.shared;
  using Source = ServerMetrics::SteadySource;
  metrics->SteadyServed(lookup.cache_hit ? Source::kCache
                        : lookup.shared  ? Source::kShared
                                         : Source::kComputed);
  return lookup;
}

std::optional<SteadyLookup> LookUpInMemory(SingleFlightCache* cache, const std::string& key,
                                           ServerMetrics* metrics) {
  std::optional<std::string> bytes = cache->GetIfInMemory(key);
  if (!bytes) return std::nullopt;
  std::optional<SteadyValue> value = SteadyValue::Decode(std::move(*bytes));
  SteadyLookup lookup;
  if (!value || !value->ParseResult(&lookup.result)) return std::nullopt;
  lookup.value = std::move(*value);
  lookup.cache_hit = true;
  metrics->SteadyServed(ServerMetrics::SteadySource::kCache);
  return lookup;
}

SteadyLookup SolveSteadyStateCached(SingleFlightCache* cache, const std::string& key,
                                    const core::Model& model,
                                    const core::SteadyStateOptions& options,
                                    const core::CancellationToken* cancel,
                                    ServerMetrics* metrics) {
  return SolveThroughCache(
      cache, key,
      [&](const core::CancellationToken* token) {
        return core::SolveSteadyState(model, options, token);
      },
      cancel, metrics);
}

}  // namespace gearrattle::server
