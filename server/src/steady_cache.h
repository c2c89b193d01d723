// A steady state through the single-flight cache, shared by SteadyState and Sweep.
//
// The cached value is the result part of a SteadyStateResponse (ToProto of the core
// result: outcome through wall_time_s, the orbit included), serialized. Only converged
// results are stored. The resolved model, key and cache_hit are not in it: they belong
// to the request (two requests with different gear geometry can share a key).
#pragma once

#include <string>

#include "cache/single_flight.h"
#include "gearrattle/cancellation.h"
#include "gearrattle/model.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::server {

struct SteadyLookup {
  v1::SteadyStateResponse result;  // the result fields only
  bool cache_hit = false;  // read from the cache backend
  bool shared = false;     // joined a concurrent caller's computation of the key
};

// Throws core::InvalidInputError when core rejects the options.
SteadyLookup SolveSteadyStateCached(SingleFlightCache* cache, const std::string& key,
                                    const core::Model& model,
                                    const core::SteadyStateOptions& options,
                                    const core::CancellationToken* cancel);

}  // namespace gearrattle::server
