// The canonical encodings behind the cache keys. Their layout is versioned by
// kCacheKeySchemaVersion (cache_key.h): any change here, including a new field or a
// new order, must bump it so that old entries stop matching instead of being misread.
#include "cache/cache_key.h"

#include <cstdint>
#include <stdexcept>

#include "cache/canonical_encoder.h"
#include "gearrattle/version.h"

namespace gearrattle::server {
namespace {

using internal::CanonicalEncoder;

constexpr std::string_view kSteadyTag = "gearrattle-steady-key";
constexpr std::string_view kSimulationTag = "gearrattle-simulation-key";
constexpr std::string_view kOrbitTag = "gearrattle-orbit-key";
constexpr std::string_view kLyapunovTag = "gearrattle-lyapunov-key";
constexpr std::string_view kSystemSteadyTag = "gearrattle-system-steady-key";
constexpr std::string_view kSystemSimulationTag = "gearrattle-system-simulation-key";
constexpr std::string_view kSystemLyapunovTag = "gearrattle-system-lyapunov-key";
constexpr std::string_view kSystemOrbitTag = "gearrattle-system-orbit-key";

// Enums are written as codes fixed here rather than as their underlying values, so
// that reordering an enum in core cannot silently change (or alias) keys.
std::uint64_t CodeOf(core::DampingLaw law) {
  switch (law) {
    case core::DampingLaw::kNonlinear: return 1;
    case core::DampingLaw::kLinear: return 2;
  }
  throw std::logic_error("cache key: unknown DampingLaw " +
                         std::to_string(static_cast<int>(law)));
}

std::uint64_t CodeOf(core::SolverKind kind) {
  switch (kind) {
    case core::SolverKind::kExact: return 1;
    case core::SolverKind::kCvode: return 2;
  }
  throw std::logic_error("cache key: unknown SolverKind " +
                         std::to_string(static_cast<int>(kind)));
}

std::uint64_t CodeOf(core::CvodeMethod method) {
  switch (method) {
    case core::CvodeMethod::kAdams: return 1;
    case core::CvodeMethod::kBdf: return 2;
  }
  throw std::logic_error("cache key: unknown CvodeMethod " +
                         std::to_string(static_cast<int>(method)));
}

// What every key starts with: which computation, the encoding and the code versions
// that produced the result, and the deployment salt (which lets an operator
// invalidate a shared cache without touching its storage).
void AppendHeader(std::string_view tag, std::string_view salt, CanonicalEncoder* out) {
  out->AppendString(tag);
  out->AppendUint64(kCacheKeySchemaVersion);
  out->AppendString(core::kModelVersion);
  out->AppendString(core::kSolverVersion);
  out->AppendString(salt);
}

void AppendModel(const core::Model& m, CanonicalEncoder* out) {
  out->AppendDouble("model.mass_kg", m.mass_kg);
  out->AppendDouble("model.half_backlash_m", m.half_backlash_m);
  out->AppendDouble("model.stiffness_n_per_m", m.stiffness_n_per_m);
  out->AppendDouble("model.damping_n_s_per_m", m.damping_n_s_per_m);
  out->AppendDouble("model.mean_force_n", m.mean_force_n);
  out->AppendDouble("model.force_amplitude_n", m.force_amplitude_n);
  out->AppendDouble("model.omega_rad_s", m.omega_rad_s);
  out->AppendDouble("model.phase_rad", m.phase_rad);
  out->AppendUint64(CodeOf(m.damping_law));
  // The damping in free flight as it acts (the law's or the override), so that an
  // override equal to the law's value cannot split a key (schema 2).
  out->AppendDouble("model.free_flight_damping", m.DampingIn(core::Region::kFreeFlight));
  // The harmonics in the order given: the sum does not depend on it, but sorting here
  // would only save a recomputation for a client that reorders them.
  out->AppendUint64(m.harmonics.size());
  for (const core::ForceHarmonic& h : m.harmonics) {
    out->AppendInt64(h.order);
    out->AppendDouble("model.harmonics.amplitude_n", h.amplitude_n);
    out->AppendDouble("model.harmonics.phase_rad", h.phase_rad);
  }
  // Schema 3: the common period and the stiffness wave (its absence as a zero count).
  out->AppendInt64(m.forcing_cycles);
  out->AppendUint64(m.mesh ? 1 : 0);
  if (m.mesh) {
    const core::MeshStiffnessWave& w = *m.mesh;
    out->AppendInt64(w.mesh_cycles);
    out->AppendDouble("model.mesh.single_pair_n_per_m", w.single_pair_n_per_m);
    out->AppendDouble("model.mesh.double_pair_n_per_m", w.double_pair_n_per_m);
    out->AppendDouble("model.mesh.contact_ratio", w.contact_ratio);
    out->AppendDouble("model.mesh.mesh_phase_rad", w.mesh_phase_rad);
    out->AppendDouble("model.mesh.driven_side_phase_rad", w.driven_side_phase_rad);
    out->AppendInt64(w.fourier_terms);
  }
}

void AppendInitialState(const core::State& state, CanonicalEncoder* out) {
  out->AppendDouble("initial_state.x_m", state.x_m);
  out->AppendDouble("initial_state.v_m_s", state.v_m_s);
}

void AppendSolver(const core::SolverOptions& solver, CanonicalEncoder* out) {
  out->AppendUint64(CodeOf(solver.kind));
  // The exact solver has no settings: CVODE's are left out so that they cannot split
  // the key of a computation they do not influence.
  if (solver.kind != core::SolverKind::kCvode) return;
  const core::CvodeOptions& cvode = solver.cvode;
  out->AppendUint64(CodeOf(cvode.method));
  out->AppendDouble("solver.cvode.relative_tolerance", cvode.relative_tolerance);
  out->AppendDouble("solver.cvode.absolute_tolerance_m", cvode.absolute_tolerance_m);
  // The step limit decides whether a run fails rather than what a successful run
  // returns; it is kept anyway because leaving out a field that matters would serve
  // wrong results, while keeping one that does not only costs a recomputation.
  out->AppendInt64(cvode.max_steps_per_period);
  // CVODE results move in their last bits between SUNDIALS releases (v6 -> v7).
  out->AppendString(core::SundialsVersion());
}

// N numbers: the given ones, zeros when none are given (an empty vector means zero).
void AppendVector(std::string_view field, const std::vector<double>& x, int n,
                  CanonicalEncoder* out) {
  for (int i = 0; i < n; ++i) {
    out->AppendDouble(field, x.empty() ? 0.0 : x[static_cast<std::size_t>(i)]);
  }
}

void AppendMatrix(std::string_view field, const core::SystemModel::Matrix& a, int n,
                  CanonicalEncoder* out) {
  for (int i = 0; i < n; ++i) {
    AppendVector(field, a.empty() ? std::vector<double>{} : a[static_cast<std::size_t>(i)], n,
                 out);
  }
}

void AppendSystem(const core::SystemModel& s, CanonicalEncoder* out) {
  const int n = s.size();
  out->AppendInt64(n);
  for (const std::string& name : s.coordinates) out->AppendString(name);
  AppendMatrix("system.mass", s.mass, n, out);
  AppendMatrix("system.stiffness", s.stiffness, n, out);
  AppendMatrix("system.damping", s.damping, n, out);
  out->AppendUint64(s.clearances.size());
  for (const core::ClearanceSpec& c : s.clearances) {
    out->AppendString(c.name);
    AppendVector("system.clearances.direction", c.direction, n, out);
    out->AppendUint64(c.upper ? 1 : 0);
    if (c.upper) out->AppendDouble("system.clearances.upper", *c.upper);
    out->AppendUint64(c.lower ? 1 : 0);
    if (c.lower) out->AppendDouble("system.clearances.lower", *c.lower);
    out->AppendDouble("system.clearances.stiffness", c.stiffness);
    out->AppendDouble("system.clearances.damping", c.damping);
  }
  out->AppendDouble("system.forcing.frequency_hz", s.forcing.frequency_hz);
  AppendVector("system.forcing.mean", s.forcing.mean, n, out);
  out->AppendUint64(s.forcing.harmonics.size());
  for (const core::SystemHarmonic& h : s.forcing.harmonics) {
    out->AppendInt64(h.order);
    AppendVector("system.forcing.harmonics.amplitude", h.amplitude, n, out);
    AppendVector("system.forcing.harmonics.phase_rad", h.phase_rad, n, out);
  }
}

// What every system key starts with: the header, the system, the start and the solver.
void AppendSystemRun(std::string_view tag, std::string_view salt, const core::SystemModel& system,
                     const std::vector<double>& q, const std::vector<double>& v,
                     const core::SolverOptions& solver, CanonicalEncoder* out) {
  AppendHeader(tag, salt, out);
  out->AppendString(core::kSystemEngineVersion);
  AppendSystem(system, out);
  AppendVector("system.initial_state.q", q, system.size(), out);
  AppendVector("system.initial_state.v", v, system.size(), out);
  AppendSolver(solver, out);
}

// A time history's sampling. block_size only cuts the same samples into different
// pieces, and report_events only selects whether the events are delivered: neither
// changes the motion, so neither is in the key.
void AppendSampling(double t_end_s, double sample_dt_s, const std::vector<double>& times,
                    CanonicalEncoder* out) {
  out->AppendDouble("t_end_s", t_end_s);
  out->AppendDouble("sample_dt_s", sample_dt_s);
  out->AppendUint64(times.size());
  for (const double t : times) out->AppendDouble("sample_times_s", t);
}

}  // namespace

std::string SteadyStateCacheKey(const core::Model& model, const core::SteadyStateOptions& options,
                                std::string_view salt) {
  CanonicalEncoder encoder;
  AppendHeader(kSteadyTag, salt, &encoder);
  AppendModel(model, &encoder);
  AppendInitialState(options.initial_state, &encoder);
  AppendSolver(options.solver, &encoder);
  encoder.AppendInt64(options.max_periods);
  encoder.AppendInt64(options.max_multiplicity);
  // The tolerance in force, so that 0 ("the solver's default") and that default
  // spelled out share a key.
  encoder.AppendDouble("x_tolerance_m", options.EffectiveTolerance());
  encoder.AppendInt64(options.samples_per_period);
  encoder.AppendInt64(options.basis == core::MetricsBasis::kAveraged ? 1 : 0);
  encoder.AppendInt64(options.average_periods);
  encoder.AppendInt64(options.average_transient_periods);
  // keep_orbit_samples is left out: it selects what is returned, not what is computed,
  // and the server stores the orbit and strips it from the answer when not wanted.
  return Sha256Hex(encoder.bytes());
}

std::string SimulationCacheKey(const core::Model& model, const core::SimulationOptions& options,
                               std::string_view salt) {
  CanonicalEncoder encoder;
  AppendHeader(kSimulationTag, salt, &encoder);
  AppendModel(model, &encoder);
  AppendInitialState(options.initial_state, &encoder);
  AppendSolver(options.solver, &encoder);
  AppendSampling(options.t_end_s, options.sample_dt_s, options.sample_times_s, &encoder);
  encoder.AppendUint64(options.ramp_to_frequency_hz ? 1 : 0);
  if (options.ramp_to_frequency_hz) {
    encoder.AppendDouble("ramp_to_frequency_hz", *options.ramp_to_frequency_hz);
  }
  return Sha256Hex(encoder.bytes());
}

std::string SystemSimulationCacheKey(const core::SystemModel& system,
                                     const core::SystemSimulationOptions& options,
                                     std::string_view salt) {
  CanonicalEncoder encoder;
  AppendSystemRun(kSystemSimulationTag, salt, system, options.initial_q, options.initial_v,
                  options.solver, &encoder);
  AppendSampling(options.t_end_s, options.sample_dt_s, options.sample_times_s, &encoder);
  return Sha256Hex(encoder.bytes());
}

std::string PeriodicOrbitCacheKey(const core::Model& model, const core::ShootingOptions& options,
                                  std::string_view salt) {
  CanonicalEncoder encoder;
  AppendHeader(kOrbitTag, salt, &encoder);
  AppendModel(model, &encoder);
  AppendInitialState(options.guess, &encoder);
  AppendSolver(options.solver, &encoder);
  encoder.AppendInt64(options.multiplicity);
  encoder.AppendInt64(options.max_iterations);
  encoder.AppendDouble("options.tolerance", options.tolerance);
  encoder.AppendInt64(options.samples_per_period);
  return Sha256Hex(encoder.bytes());
}

std::string LyapunovCacheKey(const core::Model& model, const core::LyapunovOptions& options,
                             std::string_view salt) {
  CanonicalEncoder encoder;
  AppendHeader(kLyapunovTag, salt, &encoder);
  AppendModel(model, &encoder);
  AppendInitialState(options.initial_state, &encoder);
  AppendSolver(options.solver, &encoder);
  encoder.AppendInt64(options.transient_periods);
  encoder.AppendInt64(options.periods);
  encoder.AppendInt64(options.strobe_points);
  encoder.AppendInt64(options.max_multiplicity);
  return Sha256Hex(encoder.bytes());
}

std::string SystemSteadyStateCacheKey(const core::SystemModel& system,
                                      const core::SystemSteadyOptions& options,
                                      std::string_view salt) {
  CanonicalEncoder encoder;
  AppendSystemRun(kSystemSteadyTag, salt, system, options.initial_q, options.initial_v,
                  options.solver, &encoder);
  encoder.AppendInt64(options.max_periods);
  encoder.AppendInt64(options.max_multiplicity);
  encoder.AppendDouble("options.x_tolerance_m", options.tolerance);
  encoder.AppendUint64(options.compute_floquet ? 1 : 0);
  encoder.AppendInt64(options.average_periods);
  encoder.AppendUint64(options.rate_extrema ? 1 : 0);
  return Sha256Hex(encoder.bytes());
}

std::string SystemLyapunovCacheKey(const core::SystemModel& system,
                                   const core::SystemLyapunovOptions& options,
                                   std::string_view salt) {
  CanonicalEncoder encoder;
  AppendSystemRun(kSystemLyapunovTag, salt, system, options.initial_q, options.initial_v,
                  options.solver, &encoder);
  encoder.AppendInt64(options.transient_periods);
  encoder.AppendInt64(options.periods);
  encoder.AppendInt64(options.max_multiplicity);
  encoder.AppendInt64(options.strobe_points);
  return Sha256Hex(encoder.bytes());
}

std::string SystemPeriodicOrbitCacheKey(const core::SystemModel& system,
                                        const core::SystemShootingOptions& options,
                                        std::string_view salt) {
  CanonicalEncoder encoder;
  AppendSystemRun(kSystemOrbitTag, salt, system, options.guess_q, options.guess_v,
                  options.solver, &encoder);
  encoder.AppendInt64(options.multiplicity);
  encoder.AppendInt64(options.max_iterations);
  encoder.AppendDouble("options.tolerance", options.tolerance);
  return Sha256Hex(encoder.bytes());
}

}  // namespace gearrattle::server
