// A computation through the single-flight cache, whatever its value: the lookup, the
// single flight, and what to do when a shared computation was cancelled by its owner or
// a stored value does not decode. The steady states (steady_cache.h) and the Lyapunov
// exponents (lyapunov_cache.h) are both served through it.
#pragma once

#include <functional>
#include <string>

#include "cache/single_flight.h"
#include "gearrattle/cancellation.h"

namespace gearrattle::server {

struct CachedComputation {
  // Runs the computation: its encoded value and whether it may be stored.
  std::function<SingleFlightCache::Computed()> compute;
  // Decodes a value into the caller's result; false when it does not decode.
  std::function<bool(std::string bytes)> open;
  // Whether the value opened last says its computation was cancelled.
  std::function<bool()> opened_cancelled;
  // What a computation cancelled by its caller returns, encoded: opened for a caller
  // whose own cancellation ended its wait for someone else's computation.
  std::function<std::string()> cancelled_value;
};

struct CacheSource {
  bool cache_hit = false;  // read from the backend
  bool shared = false;     // joined a concurrent caller's computation of the key
};

// Opens (through `computation.open`) the value for `key`: stored, shared or computed.
// A value computed by a caller who was then cancelled is not used: the computation
// runs again (a few times at most, then outside single flight). A stored value that
// does not decode is recomputed and replaced.
CacheSource ComputeThroughCache(SingleFlightCache* cache, const std::string& key,
                                const CachedComputation& computation,
                                const core::CancellationToken* cancel);

}  // namespace gearrattle::server
