// A steady state through the single-flight cache, shared by SteadyState and Sweep.
//
// The cached value is a SteadyValue (steady_value.h): the result, the orbit's shape and
// its samples, stored whole and read by parts. Converged results and motion that does not
// repeat are stored, not failures or cancelled runs. The resolved model, key and
// cache_hit are not in it: they belong to the request (two requests with different gear
// geometry can share a key).
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "cache/single_flight.h"
#include "gearrattle/cancellation.h"
#include "gearrattle/model.h"
#include "gearrattle/steady_state.h"
#include "src/metrics.h"
#include "src/steady_value.h"

namespace gearrattle::server {

struct SteadyLookup {
  SteadyValue value;
  v1::SteadyResult result;  // parsed from `value`
  bool cache_hit = false;   // read from the cache backend
  bool shared = false;      // joined a concurrent caller's computation of the key
};

// Any computation whose answer is a steady-state result (a steady state, a periodic orbit
// found by shooting), keyed by the caller. Counts the result's source in `metrics`.
using SteadySolver = std::function<core::SteadyStateResult(const core::CancellationToken*)>;
SteadyLookup SolveThroughCache(SingleFlightCache* cache, const std::string& key,
                               const SteadySolver& solve, const core::CancellationToken* cancel,
                               ServerMetrics* metrics);

// The stored result for `key` if the cache holds it in memory (a hit that needs no disk,
// no network and no computation), counted in `metrics` as served from the cache;
// nullopt otherwise, also when the entry does not decode (the full lookup then deals
// with it).
std::optional<SteadyLookup> LookUpInMemory(SingleFlightCache* cache, const std::string& key,
                                           ServerMetrics* metrics);

// Throws core::InvalidInputError when core rejects the options. Counts the result's
// source in `metrics`.
SteadyLookup SolveSteadyStateCached(SingleFlightCache* cache, const std::string& key,
                                    const core::Model& model,
                                    const core::SteadyStateOptions& options,
                                    const core::CancellationToken* cancel,
                                    ServerMetrics* metrics);

}  // namespace gearrattle::server
