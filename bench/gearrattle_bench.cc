// Benchmarks of core: the paper's cases per solver and damping law, and a 1000-point
// alpha sweep on one and two threads. Run with --benchmark_repetitions and read the
// medians (docs/performance.md has the command and the numbers).
#include <benchmark/benchmark.h>

#include <string>

#include "gearrattle/model.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/sweep.h"

namespace gearrattle::core {
namespace {

// Steady state from rest at the defaults (20 Hz), metrics included, orbit samples not
// kept (the metrics still walk the orbit once with critical-point search).
void PaperCase(benchmark::State& state, SolverKind solver, DampingLaw law, double alpha) {
  LoadingSpec loading;
  loading.load_ratio = alpha;
  const Model model = ResolveModel(GearPairSpec{}, loading, law).model;
  SteadyStateOptions options;
  options.solver.kind = solver;
  options.keep_orbit_samples = false;
  int periods = 0;
  for (auto _ : state) {
    const SteadyStateResult r = SolveSteadyState(model, options);
    if (!r.converged()) state.SkipWithError("steady state did not converge");
    periods = r.periods_to_converge;
    benchmark::DoNotOptimize(r.metrics.x_max_m);
  }
  state.counters["periods"] = periods;
}

void AlphaSweep1000(benchmark::State& state, int threads) {
  SweepSpec spec;
  spec.damping_law = DampingLaw::kNonlinear;
  spec.inner = SweepAxis::Linear(SweepParameter::kLoadRatio, 0.3, 1.2, 1000);
  spec.steady.keep_orbit_samples = false;
  spec.threads = threads;
  for (auto _ : state) {
    const SweepSummary summary = RunSweep(spec);
    benchmark::DoNotOptimize(summary.points.back().result.metrics.x_max_m);
  }
  state.counters["points_per_s"] =
      benchmark::Counter(1000.0, benchmark::Counter::kIsIterationInvariantRate);
}

int RegisterAll() {
  for (SolverKind solver : {SolverKind::kExact, SolverKind::kCvode}) {
    for (DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
      for (double alpha : {0.5, 0.996, 2.0}) {
        const std::string alpha_text = alpha == 0.5 ? "0.5" : alpha == 2.0 ? "2" : "0.996";
        const std::string name = "BM_PaperCase/" + std::string(ToString(solver)) + "/" +
                                 std::string(ToString(law)) + "/" + alpha_text;
        benchmark::RegisterBenchmark(name.c_str(), PaperCase, solver, law, alpha)
            ->Unit(benchmark::kMillisecond);
      }
    }
  }
  for (int threads : {1, 2}) {
    const std::string name = "BM_AlphaSweep1000/threads:" + std::to_string(threads);
    benchmark::RegisterBenchmark(name.c_str(), AlphaSweep1000, threads)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  return 0;
}

const int registered = RegisterAll();

}  // namespace
}  // namespace gearrattle::core

BENCHMARK_MAIN();
