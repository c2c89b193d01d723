#include "src/system_steady_cache.h"

#include "src/cached_computation.h"
#include "src/conversion.h"

namespace gearrattle::server {
namespace {

std::string Encode(const core::SystemSteadyResult& result) {
  v1::SystemSteadyResult message;
  ToProto(result, &message);
  return message.SerializeAsString();
}

void CountSource(const SystemSteadyLookup& lookup, ServerMetrics* metrics) {
  using Source = ServerMetrics::SteadySource;
  metrics->SteadyServed(lookup.cache_hit ? Source::kCache
                        : lookup.shared  ? Source::kShared
                                         : Source::kComputed);
}

}  // namespace

SystemSteadyLookup SolveSystemSteadyStateCached(SingleFlightCache* cache, const std::string& key,
                                                const core::SystemModel& system,
                                                const core::SystemSteadyOptions& options,
                                                const core::CancellationToken* cancel,
                                                ServerMetrics* metrics) {
  return SolveSystemThroughCache(
      cache, key,
      [&](const core::CancellationToken* token) {
        return core::SolveSystemSteadyState(system, options, token);
      },
      cancel, metrics);
}

SystemSteadyLookup SolveSystemThroughCache(SingleFlightCache* cache, const std::string& key,
                                           const SystemSteadySolver& solve,
                                           const core::CancellationToken* cancel,
                                           ServerMetrics* metrics) {
  SystemSteadyLookup lookup;
  CachedComputation computation;
  computation.compute = [&]() -> SingleFlightCache::Computed {
    const core::SystemSteadyResult result = solve(cancel);
    // Averaged metrics are as deterministic as an orbit's: stored too (a cancelled or
    // failed averaging has none: its outcome is not kNotConverged).
    const bool averaged = result.outcome == core::SteadyOutcome::kNotConverged && result.averaged_periods > 0;
    return {Encode(result), result.converged() || averaged};
  };
  computation.open = [&](const std::string& bytes) {
    lookup.result.Clear();
    return lookup.result.ParseFromString(bytes);
  };
  computation.opened_cancelled = [&] {
    return lookup.result.outcome() == v1::STEADY_OUTCOME_CANCELLED;
  };
  computation.cancelled_value = [] {
    core::SystemSteadyResult result;
    result.outcome = core::SteadyOutcome::kCancelled;
    result.message = "cancelled by the caller";
    return Encode(result);
  };
  const CacheSource source = ComputeThroughCache(cache, key, computation, cancel);
  lookup.cache_hit = source.cache_hit;
  lookup.shared = source.shared;
  CountSource(lookup, metrics);
  return lookup;
}

std::optional<SystemSteadyLookup> LookUpSystemInMemory(SingleFlightCache* cache,
                                                       const std::string& key,
                                                       ServerMetrics* metrics) {
  std::optional<std::string> bytes = cache->GetIfInMemory(key);
  if (!bytes) return std::nullopt;
  SystemSteadyLookup lookup;
  if (!lookup.result.ParseFromString(*bytes)) return std::nullopt;
  lookup.cache_hit = true;
  CountSource(lookup, metrics);
  return lookup;
}

}  // namespace gearrattle::server
