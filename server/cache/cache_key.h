// Cache keys: SHA-256 (hex) over an explicit canonical byte encoding of everything that
// determines a steady-state result. Never protobuf serialization, which is not canonical.
#pragma once

#include <string>
#include <string_view>

#include "gearrattle/model.h"
#include "gearrattle/simulate.h"
#include "gearrattle/steady_state.h"

namespace gearrattle::server {

// Version of the encoding below; bump on any change to it.
inline constexpr int kCacheKeySchemaVersion = 1;

// Key of a steady-state computation: the resolved SI model (so that requests that differ
// only in how they were expressed share a key), the initial state, the solver and
// every option that changes the result, the model/solver versions and a deployment salt.
// -0.0 is folded to +0.0; NaN and infinities are rejected before this point.
std::string SteadyStateCacheKey(const core::Model& model, const core::SteadyStateOptions& options,
                                std::string_view salt);

// Key of a simulation (reported in its header; simulations are not cached).
std::string SimulationCacheKey(const core::Model& model, const core::SimulationOptions& options,
                               std::string_view salt);

// Lower-case hex SHA-256 of bytes (OpenSSL EVP).
std::string Sha256Hex(std::string_view bytes);

}  // namespace gearrattle::server
