// Cache keys: SHA-256 (hex) over an explicit canonical byte encoding of everything that
// determines a steady-state result. Never protobuf serialization, which is not canonical.
#pragma once

#include <string>
#include <string_view>

#include "gearrattle/lyapunov.h"
#include "gearrattle/model.h"
#include "gearrattle/periodic_orbit.h"
#include "gearrattle/simulate.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/system_continuation.h"
#include "gearrattle/system_lyapunov.h"
#include "gearrattle/system_simulate.h"
#include "gearrattle/system_steady_state.h"

namespace gearrattle::server {

// Version of the encoding below; bump on any change to it.
// 2: harmonics, free-flight damping; 3: the common period and the mesh stiffness wave;
// 4: the steady state's averaging options (and the systems' simulation and strobe keys).
inline constexpr int kCacheKeySchemaVersion = 4;

// Key of a steady-state computation: the resolved SI model (so that requests that differ
// only in how they were expressed share a key), the initial state, the solver and
// every option that changes the result, the model/solver versions and a deployment salt.
// -0.0 is folded to +0.0; NaN and infinities are rejected before this point (meeting
// one anyway throws core::InvalidInputError naming the field).
//
// The encoding, in order (integers as 8-byte little-endian, doubles as the 8-byte
// little-endian IEEE-754 bit pattern, strings as their length then their bytes):
//   "gearrattle-steady-key", kCacheKeySchemaVersion, core::kModelVersion,
//   core::kSolverVersion, salt;
//   the model: mass, b, k, c, F_m, F_p, omega, phase, damping law (a fixed code),
//   the free-flight damping as it acts, the number of harmonics and each one's order,
//   amplitude and phase;
//   the initial state x, v;
//   the solver kind (a fixed code) and, for CVODE only, its method, relative and
//   absolute tolerances, max steps per period and the SUNDIALS version;
//   max_periods, max_multiplicity, EffectiveTolerance(), samples_per_period;
//   (schema 4) the metrics basis asked for (0 periodic, 1 averaged), average_periods,
//   average_transient_periods.
// keep_orbit_samples is not part of it: it changes what is returned, not what is
// computed (the server stores the orbit and strips it).
std::string SteadyStateCacheKey(const core::Model& model, const core::SteadyStateOptions& options,
                                std::string_view salt);

// Key of a simulation (reported in its header; simulations are not cached). The same
// header, model, initial state and solver as above under the tag
// "gearrattle-simulation-key", then t_end, sample_dt and the sample times (count, then
// each). block_size and report_events only change how the same motion is delivered
// and are left out.
std::string SimulationCacheKey(const core::Model& model, const core::SimulationOptions& options,
                               std::string_view salt);

// Key of a periodic orbit found by shooting: the same header, model and solver under the
// tag "gearrattle-orbit-key", the guess (as the initial state), then multiplicity,
// max_iterations, tolerance and samples_per_period.
std::string PeriodicOrbitCacheKey(const core::Model& model, const core::ShootingOptions& options,
                                  std::string_view salt);

// Key of a Lyapunov computation: the header, model, initial state and solver under the
// tag "gearrattle-lyapunov-key", then transient_periods, periods, strobe_points and
// max_multiplicity. A bifurcation diagram's values use it too, their initial state being
// the state carried from the previous value.
std::string LyapunovCacheKey(const core::Model& model, const core::LyapunovOptions& options,
                             std::string_view salt);

// Key of a coupled system's steady state, under the tag "gearrattle-system-steady-key":
// the header; core::kSystemEngineVersion (in every system key); N and the coordinate names; the mass, stiffness and damping matrices row
// by row (an empty stiffness or damping as N x N zeros, so that omitting a zero matrix
// and spelling it out share a key); the clearances (count, then each one's name,
// direction, whether each stop is given and its value, stiffness, damping); the forcing
// (frequency, mean as N numbers, the harmonics in the order given: order, amplitudes,
// phases as N numbers each); the initial q and v as N numbers each; the solver; then
// max_periods, max_multiplicity, the tolerance as given (0 for the default),
// compute_floquet, average_periods and rate_extrema. Names are in the key because they are in the result.
// Key of a system's time history: the header under "gearrattle-system-simulation-key",
// the system, the initial q and v, the solver, then t_end_s, sample_dt_s and the sample
// times as the gear pair's simulation key has them.
std::string SystemSimulationCacheKey(const core::SystemModel& system,
                                     const core::SystemSimulationOptions& options,
                                     std::string_view salt);

std::string SystemSteadyStateCacheKey(const core::SystemModel& system,
                                      const core::SystemSteadyOptions& options,
                                      std::string_view salt);

// Key of a system's periodic orbit by shooting: the header under
// "gearrattle-system-orbit-key", the system, the guess (q, v), the solver, then
// multiplicity, max_iterations and tolerance.
std::string SystemPeriodicOrbitCacheKey(const core::SystemModel& system,
                                        const core::SystemShootingOptions& options,
                                        std::string_view salt);

// Key of a system's Lyapunov spectrum: the header under "gearrattle-system-lyapunov-key",
// the system as above, the initial q and v, the solver, then transient_periods, periods
// and max_multiplicity.
std::string SystemLyapunovCacheKey(const core::SystemModel& system,
                                   const core::SystemLyapunovOptions& options,
                                   std::string_view salt);

// Lower-case hex SHA-256 of bytes (OpenSSL EVP).
std::string Sha256Hex(std::string_view bytes);

}  // namespace gearrattle::server
