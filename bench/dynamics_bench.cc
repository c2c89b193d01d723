// Benchmarks of the nonlinear dynamics (docs/performance.md, "Dynamics"): what the exact
// Floquet multipliers add to a steady state, a 200-point frequency continuation of the
// GSLD alpha 5 case, and Lyapunov exponents over 10^4 periods at 1 kHz.
#include <benchmark/benchmark.h>

#include "gearrattle/continuation.h"
#include "gearrattle/lyapunov.h"
#include "gearrattle/model.h"
#include "gearrattle/steady_state.h"

namespace gearrattle::core {
namespace {

Model At(DampingLaw law, double alpha, double frequency_hz) {
  LoadingSpec loading;
  loading.load_ratio = alpha;
  loading.frequency_hz = frequency_hz;
  return ResolveModel(GearPairSpec{}, loading, law).model;
}

// A steady state from rest, metrics included, orbit samples not kept; with or without
// the multipliers (the tangent rides along the metrics pass, one orbit).
void SteadyState(benchmark::State& state, double alpha, double frequency_hz, bool floquet) {
  const Model model = At(DampingLaw::kNonlinear, alpha, frequency_hz);
  SteadyStateOptions options;
  options.keep_orbit_samples = false;
  options.compute_floquet = floquet;
  for (auto _ : state) {
    const SteadyStateResult r = SolveSteadyState(model, options);
    if (!r.converged()) state.SkipWithError("steady state did not converge");
    if (floquet != r.floquet.computed) state.SkipWithError("multipliers not as asked");
    benchmark::DoNotOptimize(r.floquet.multipliers[0].re);
  }
}

BENCHMARK_CAPTURE(SteadyState, paper_20Hz_alpha0.5_plain, 0.5, 20.0, false);
BENCHMARK_CAPTURE(SteadyState, paper_20Hz_alpha0.5_floquet, 0.5, 20.0, true);
BENCHMARK_CAPTURE(SteadyState, 1kHz_alpha0.5_plain, 0.5, 1000.0, false);
BENCHMARK_CAPTURE(SteadyState, 1kHz_alpha0.5_floquet, 0.5, 1000.0, true);
BENCHMARK_CAPTURE(SteadyState, 3100Hz_alpha0.5_plain, 0.5, 3100.0, false);
BENCHMARK_CAPTURE(SteadyState, 3100Hz_alpha0.5_floquet, 0.5, 3100.0, true);

// 200 branch points of the GSLD alpha 5 resonance from 2000 Hz, folds and grazings
// located on the way (max_step 0.005: the 200 points end before 9000 Hz).
void ContinuationGsld5(benchmark::State& state) {
  ContinuationSpec spec;
  spec.damping_law = DampingLaw::kLinear;
  spec.loading.load_ratio = 5.0;
  spec.start = 2000.0;
  spec.stop = 9000.0;
  spec.max_points = 200;
  spec.max_step = 0.005;
  spec.steady.samples_per_period = 64;
  std::size_t points = 0;
  for (auto _ : state) {
    points = 0;
    const ContinuationSummary summary =
        Continue(spec, nullptr, [&](const BranchPoint&) { ++points; });
    if (summary.end != BranchEnd::kMaxPoints) state.SkipWithError(summary.message.c_str());
  }
  state.counters["points"] = static_cast<double>(points);
}
BENCHMARK(ContinuationGsld5)->Unit(benchmark::kMillisecond);

// Time-varying mesh stiffness (docs/mesh-stiffness.md): the steady state of f = 2 kHz
// with the mesh at 4 kHz (K1 0.8e8, K2 1.2e8 N/m, epsilon 1.6), alpha 0.5, from rest,
// with the multipliers; beside it the same forcing at the constant k_mean, so that the
// ratio is the cost of the scheduled stiffness switches (and the other orbit they make).
void MeshStiffnessSteadyState(benchmark::State& state, bool wave, SolverKind solver) {
  GearPairSpec gear;
  if (wave) {
    MeshCycleSpec mesh;
    mesh.mesh_frequency_hz = 4000.0;
    mesh.single_tooth_stiffness_n_per_m = 0.8e8;
    mesh.double_tooth_stiffness_n_per_m = 1.2e8;
    mesh.contact_ratio = 1.6;
    gear.mesh_cycle = mesh;
  } else {
    gear.mesh_stiffness_n_per_m = 1.04e8;
  }
  LoadingSpec loading;
  loading.load_ratio = 0.5;
  loading.frequency_hz = 2000.0;
  const Model model = ResolveModel(gear, loading, DampingLaw::kNonlinear).model;
  SteadyStateOptions options;
  options.keep_orbit_samples = false;
  options.solver.kind = solver;
  for (auto _ : state) {
    const SteadyStateResult r = SolveSteadyState(model, options);
    if (!r.converged()) state.SkipWithError("steady state did not converge");
    benchmark::DoNotOptimize(r.floquet.multipliers[0].re);
  }
}
BENCHMARK_CAPTURE(MeshStiffnessSteadyState, constant_kmean_exact, false, SolverKind::kExact)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(MeshStiffnessSteadyState, wave_exact, true, SolverKind::kExact)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(MeshStiffnessSteadyState, wave_cvode, true, SolverKind::kCvode)
    ->Unit(benchmark::kMillisecond);

// 10^4 periods of tangent map and QR at 1 kHz (no transient): a periodic attractor
// (alpha 0.5) and a chaotic one (alpha 0.3).
void Lyapunov(benchmark::State& state, double alpha) {
  const Model model = At(DampingLaw::kNonlinear, alpha, 1000.0);
  LyapunovOptions options;
  options.transient_periods = 0;
  options.periods = 10000;
  for (auto _ : state) {
    const LyapunovResult r = ComputeLyapunov(model, options);
    benchmark::DoNotOptimize(r.exponents[0]);
  }
  state.counters["periods"] = options.periods;
}
BENCHMARK_CAPTURE(Lyapunov, 1kHz_alpha0.5_periodic, 0.5)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(Lyapunov, 1kHz_alpha0.3_chaotic, 0.3)->Unit(benchmark::kMillisecond);

// Motion that never settles (1 kHz, alpha 0.3): the 2000 periods of the strobe iteration,
// then its metrics averaged over `periods` (docs/rattle.md, "Averaged metrics"); 20 is
// the least averaging, 1000 the default. And a periodic orbit (alpha 0.5) forced to the
// averaged basis over 1000 periods, against SteadyState/1kHz_alpha0.5_floquet.
void AveragedSteadyState(benchmark::State& state, double alpha, int periods, bool always) {
  const Model model = At(DampingLaw::kNonlinear, alpha, 1000.0);
  SteadyStateOptions options;
  options.keep_orbit_samples = false;
  options.average_periods = periods;
  if (always) options.basis = MetricsBasis::kAveraged;
  for (auto _ : state) {
    const SteadyStateResult r = SolveSteadyState(model, options);
    if (r.metrics_basis != MetricsBasis::kAveraged) state.SkipWithError("not averaged");
    benchmark::DoNotOptimize(r.uncertainty.impact_energy_rate_w);
  }
}
BENCHMARK_CAPTURE(AveragedSteadyState, 1kHz_alpha0.3_chaotic_avg20, 0.3, 20, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(AveragedSteadyState, 1kHz_alpha0.3_chaotic_avg1000, 0.3, 1000, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(AveragedSteadyState, 1kHz_alpha0.5_periodic_avg1000, 0.5, 1000, true)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace gearrattle::core
