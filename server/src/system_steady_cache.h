// A coupled system's steady state through the single-flight cache. The stored value is
// the serialized v1::SystemSteadyResult (a few hundred bytes per coordinate and
// clearance); only converged results are stored.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "cache/single_flight.h"
#include "gearrattle/cancellation.h"
#include "gearrattle/system_steady_state.h"
#include "gearrattle/v1/gearrattle.pb.h"
#include "src/metrics.h"

namespace gearrattle::server {

struct SystemSteadyLookup {
  v1::SystemSteadyResult result;
  bool cache_hit = false;  // read from the cache backend
  bool shared = false;     // joined a concurrent caller's computation of the key
};

// Any computation whose answer is a system's steady-state result (a steady state, a
// periodic orbit by shooting), keyed by the caller; counted in `metrics`.
using SystemSteadySolver =
    std::function<core::SystemSteadyResult(const core::CancellationToken*)>;
SystemSteadyLookup SolveSystemThroughCache(SingleFlightCache* cache, const std::string& key,
                                           const SystemSteadySolver& solve,
                                           const core::CancellationToken* cancel,
                                           ServerMetrics* metrics);

// Throws core::InvalidInputError when core rejects the system or the options. Counts the
// result's source in `metrics` (as the gear pair's steady states).
SystemSteadyLookup SolveSystemSteadyStateCached(SingleFlightCache* cache, const std::string& key,
                                                const core::SystemModel& system,
                                                const core::SystemSteadyOptions& options,
                                                const core::CancellationToken* cancel,
                                                ServerMetrics* metrics);

// The stored result if the cache holds it in memory; nullopt otherwise (also when it does
// not parse: the full lookup then recomputes it).
std::optional<SystemSteadyLookup> LookUpSystemInMemory(SingleFlightCache* cache,
                                                       const std::string& key,
                                                       ServerMetrics* metrics);

}  // namespace gearrattle::server
