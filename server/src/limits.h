// What a single request may ask of this server. Over a limit the answer is
// RESOURCE_EXHAUSTED (the request is well formed, the deployment will not run it); the
// values are reported by Describe so that clients can split work beforehand.
#pragma once

#include <cstdint>

#include "gearrattle/bifurcation.h"
#include "gearrattle/continuation.h"
#include "gearrattle/lyapunov.h"
#include "gearrattle/periodic_orbit.h"
#include "gearrattle/simulate.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/sweep_plan.h"
#include "gearrattle/spectrum.h"
#include "gearrattle/system.h"
#include "gearrattle/system_bifurcation.h"
#include "gearrattle/system_continuation.h"
#include "gearrattle/system_lyapunov.h"
#include "gearrattle/system_simulate.h"
#include "gearrattle/system_steady_state.h"

namespace gearrattle::server {

struct ServiceLimits {
  // Samples one Simulate stream may carry (10^8 required: about 5 GB on the wire with
  // every channel, streamed in chunks, never held in memory).
  std::uint64_t max_samples_per_simulation = 100'000'000;
  // Simulated time of one Simulate call. The exact solver covers about 6000 periods of
  // the default model a second on one core, so 10^4 s at 20 Hz is about half a minute
  // of solver work (plus the samples: about 2 * 10^7 a second).
  double max_simulated_time_s = 1e4;
  // Forcing periods of one Simulate call: simulated seconds alone do not bound the work,
  // since the frequency may be up to 1000 w_n. 10^6 periods is a few minutes of exact
  // solver work at worst (it covers about 6000 periods of the default model a second).
  double max_simulated_periods = 1e6;
  // Grid points of one Sweep (10^5 required).
  std::uint64_t max_sweep_points = 100'000;
  // SteadyOptions.max_periods, per SteadyState call and per sweep point.
  int max_periods = 1'000'000;
  // SteadyOptions.samples_per_period: the orbit of a steady state is held in memory and
  // returned in one message (k samples_per_period + 1 samples, about 50 bytes each).
  int max_samples_per_period = 8192;
  // Samples of one steady orbit, max_multiplicity * samples_per_period + 1 at most: one
  // response message and one cache entry (about 50 bytes a sample: 3.3 MB, below the
  // 4 MiB default message limit of clients).
  std::int64_t max_orbit_samples = 65536;
  // Samples per SimulateChunk: the default, and the largest a request may ask for
  // (32768 samples with every channel is about 1.6 MB, far below the 4 MiB message
  // limit of default clients).
  std::uint32_t default_chunk_samples = 4096;
  std::uint32_t max_chunk_samples = 32768;
  // ContinuationOptions.max_points: a branch point costs a few map evaluations, about
  // 0.2 ms at the defaults (a 200-point branch takes ~0.05 s), so 10^4 points is seconds.
  int max_branch_points = 10'000;
  // Forcing periods of one Lyapunov call (transient_periods + periods): the exact solver
  // with its tangent covers 2-10 * 10^4 periods a second at 1 kHz, so 2 * 10^6 periods is
  // under two minutes, like the Simulate bound.
  std::int64_t max_lyapunov_periods = 2'000'000;
  // Forcing periods of one Bifurcation call, over all values and both passes.
  std::int64_t max_diagram_periods = 10'000'000;
  std::uint64_t max_diagram_values = 10'000;
  // LyapunovOptions.strobe_points: 16 bytes each in one message (1.6 MB at the limit).
  int max_strobe_points = 100'000;
  // Gears of one Gearbox request: a manual transmission has up to a dozen loose gears;
  // each is one steady state, solved in parallel.
  std::uint64_t max_gearbox_gears = 15;
  // Coordinates, clearances and harmonics of one coupled system. A steady state of N
  // coordinates costs about N^3 per arc (its eigen-decompositions and 2N x 2N
  // transitions), so N = 32 is still a fraction of a second per period. Beyond them a
  // system is INVALID_ARGUMENT (core::ValidateSystem names the field).
  core::SystemLimits system;
};

// Throw ServiceError(kLimit) naming the field, its value and the limit.
void CheckSimulationLimits(const core::Model& model, const core::SimulationOptions& options,
                           std::uint64_t expected_samples, const ServiceLimits& limits);
void CheckSystemSimulationLimits(const core::SystemModel& system,
                                 const core::SystemSimulationOptions& options,
                                 std::uint64_t expected_samples, const ServiceLimits& limits);
void CheckSteadyLimits(const core::SteadyStateOptions& options, const ServiceLimits& limits);
void CheckSystemSteadyLimits(const core::SystemSteadyOptions& options,
                             const ServiceLimits& limits);
void CheckSystemContinuationLimits(const core::SystemContinuationSpec& spec,
                                   const ServiceLimits& limits);
// The grid (inner x outer, if any) counted without building it, and the steady options.
void CheckSystemSweepLimits(const core::SweepAxis& inner, const core::SweepAxis* outer,
                            const core::SystemSteadyOptions& options, const ServiceLimits& limits);
void CheckSystemLyapunovLimits(const core::SystemLyapunovOptions& options, int coordinates,
                               const ServiceLimits& limits);
// Counts the grid without building it, so an oversized one costs nothing.
void CheckSweepLimits(const core::SweepSpec& spec, const ServiceLimits& limits);
void CheckShootingLimits(const core::ShootingOptions& options, const ServiceLimits& limits);
void CheckContinuationLimits(const core::ContinuationSpec& spec, const ServiceLimits& limits);
void CheckLyapunovLimits(const core::LyapunovOptions& options, const ServiceLimits& limits);
// Counts the axis without building it.
void CheckDiagramLimits(const core::BifurcationSpec& spec, const ServiceLimits& limits);
// A spectrum's samples against the simulation limits: the periods analysed times
// samples_per_period, and the order spectrum's orbit (max_multiplicity times
// order_samples_per_period, core::OrderSamplesPerPeriod).
void CheckSpectrumLimits(const core::SpectrumOptions& options, int order_samples_per_period,
                         const ServiceLimits& limits);
void CheckSystemDiagramLimits(const core::SystemBifurcationSpec& spec, const ServiceLimits& limits);
void CheckGearboxLimits(std::uint64_t gears, const ServiceLimits& limits);

}  // namespace gearrattle::server
