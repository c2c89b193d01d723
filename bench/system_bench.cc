// Benchmarks of the system engine (docs/performance.md, "Systems"): the exact steady state
// of the two-mesh idler train (examples/systems/idler_train.json) at 2400 Hz, as the
// scipy peer (bench/peers/scipy_system_peer.py) computes it; a 200-point continuation of
// its branch; and the cost of an arc against N, on chains of N masses with a backlash
// between the first two and a stop on the last.
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "gearrattle/system.h"
#include "gearrattle/system_continuation.h"
#include "gearrattle/system_steady_state.h"
#include "system_test_models.h"  // IdlerTrain: examples/systems/idler_train.json in code

namespace gearrattle::core {
namespace {

void IdlerTrainSteadyState(benchmark::State& state, SolverKind kind, bool newton) {
  const SystemModel system = IdlerTrain(2400.0);
  SystemSteadyOptions options;
  options.solver.kind = kind;
  options.newton_acceleration = newton;
  SolverStatistics statistics;
  for (auto _ : state) {
    const SystemSteadyResult r = SolveSystemSteadyState(system, options);
    if (!r.converged()) state.SkipWithError("the idler train did not converge");
    statistics = r.statistics;
    benchmark::DoNotOptimize(r.strobe_states.back()[0]);
  }
  state.counters["segments"] = static_cast<double>(statistics.segments);
  state.counters["evaluations"] = static_cast<double>(statistics.evaluations);
  state.counters["root_searches"] = static_cast<double>(statistics.root_searches);
}
BENCHMARK_CAPTURE(IdlerTrainSteadyState, exact, SolverKind::kExact, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(IdlerTrainSteadyState, cvode, SolverKind::kCvode, true)->Unit(benchmark::kMillisecond);
// The plain stroboscopic iteration, as the scipy peer iterates (no Newton steps).
BENCHMARK_CAPTURE(IdlerTrainSteadyState, exact_plain, SolverKind::kExact, false)
    ->Unit(benchmark::kMillisecond);

// 200 points of the idler train's branch from 3.5 kHz down (max_step 0.002: the 200
// points end before 1 kHz), events located on the way.
void IdlerTrainContinuation(benchmark::State& state) {
  SystemContinuationSpec spec;
  spec.system = IdlerTrain(3500.0);
  spec.start = 3500.0;
  spec.stop = 1000.0;
  spec.max_points = 200;
  spec.max_step = 0.002;
  for (auto _ : state) {
    const ContinuationSummary summary = ContinueSystem(spec, nullptr, [](const SystemBranchPoint&) {});
    if (summary.end != BranchEnd::kMaxPoints) {
      state.SkipWithError(("ended " + std::string(ToString(summary.end)) + " after " +
                           std::to_string(summary.points) + " points")
                              .c_str());
    }
  }
}
BENCHMARK(IdlerTrainContinuation)->Unit(benchmark::kMillisecond);

// A chain of n unit masses between walls (springs 1), damping 0.02 K, a backlash of
// +-0.2 between the first two and a stop at 0.5 on the last, forced on the first at
// 1 rad/s (inside the chain's band for every n here): every period has contacts.
SystemModel Chain(int n) {
  SystemModel s;
  s.mass.assign(static_cast<std::size_t>(n), std::vector<double>(static_cast<std::size_t>(n), 0.0));
  s.stiffness = s.mass;
  for (int i = 0; i < n; ++i) {
    s.coordinates.push_back("q" + std::to_string(i + 1));
    s.mass[i][i] = 1.0;
    s.stiffness[i][i] = 2.0;
    if (i + 1 < n) s.stiffness[i][i + 1] = s.stiffness[i + 1][i] = -1.0;
  }
  s.damping = s.stiffness;
  for (auto& row : s.damping) {
    for (double& x : row) x *= 0.02;
  }
  std::vector<double> first(static_cast<std::size_t>(n), 0.0), last = first, pair = first;
  first[0] = 1.0;
  last[static_cast<std::size_t>(n - 1)] = 1.0;
  if (n >= 2) {
    pair[0] = 1.0;
    pair[1] = -1.0;
    s.clearances.push_back({"pair", pair, 0.2, -0.2, 20.0, 0.1});
  }
  s.clearances.push_back({"stop", last, 0.5, std::nullopt, 20.0, 0.1});
  s.forcing.frequency_hz = 1.0 / (2.0 * M_PI);
  std::vector<double> amplitude = first;
  amplitude[0] = 1.5;
  s.forcing.harmonics = {{1, amplitude, {}}};
  return s;
}

// 50 forcing periods from rest; time per arc (segment) in the counters.
void ChainArcs(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const SystemModel system = Chain(n);
  SystemSteadyOptions options;
  options.max_periods = 50;
  options.compute_floquet = false;
  std::int64_t segments = 0;
  for (auto _ : state) {
    const SystemSteadyResult r = SolveSystemSteadyState(system, options);
    segments = r.statistics.segments;
    benchmark::DoNotOptimize(r.outcome);
  }
  state.counters["segments"] = static_cast<double>(segments);
  state.counters["per_segment"] = benchmark::Counter(
      static_cast<double>(segments) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(ChainArcs)->Arg(1)->Arg(2)->Arg(4)->Arg(8)->Arg(16)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace gearrattle::core
