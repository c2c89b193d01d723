// Benchmarks of core: the paper's cases per solver and damping law, one closed-form
// evaluation per region, and a 1000-point alpha sweep on one and two threads. Run with
// --benchmark_repetitions and read the medians (docs/performance.md has the command and
// the numbers). `--peer-orbits=PATH` instead writes the orbits bench/peers compares with.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstring>
#include <string>

#include "contact_motion.h"
#include "free_flight_motion.h"
#include "gearrattle/model.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/sweep.h"
#include "paper_cases.h"
#include "peer_orbits.h"

namespace gearrattle::core {
namespace {

// Steady state from rest at the defaults (20 Hz), metrics and multipliers included, orbit
// samples not kept (the metrics still walk the orbit once with critical-point search),
// envelopes only with `envelopes` (as the services solve: BM_PaperCaseWithEnvelopes).
// `method` is CVODE's linear multistep family (Adams, the default, or BDF); the exact
// solver ignores it.
void PaperCase(benchmark::State& state, SolverKind solver, CvodeMethod method, DampingLaw law,
               double alpha, bool envelopes) {
  const Model model = bench::PaperModel(law, alpha);
  SteadyStateOptions options;
  options.solver.kind = solver;
  options.solver.cvode.method = method;
  options.keep_orbit_samples = false;
  options.compute_envelopes = envelopes;
  int periods = 0;
  std::int64_t segments = 0;
  for (auto _ : state) {
    const SteadyStateResult r = SolveSteadyState(model, options);
    if (!r.converged()) state.SkipWithError("steady state did not converge");
    periods = r.periods_to_converge;
    segments = r.statistics.segments;
    benchmark::DoNotOptimize(r.metrics.x_max_m);
  }
  state.counters["periods"] = periods;
  // Arcs (region switches + period ends) of the whole run, metrics period included.
  state.counters["segments"] = static_cast<double>(segments);
}

// The cost of one closed-form evaluation (x, v, a, jerk at one time), the unit of the
// limit estimate in docs/performance.md. Times spread over a bounce (contact) or a free
// flight (free flight) so that no branch is always taken the same way.
template <typename Motion>
void Evaluate(benchmark::State& state, const Motion& motion, double span) {
  constexpr int kPoints = 64;
  double sum = 0.0;
  for (auto _ : state) {
    for (int i = 0; i < kPoints; ++i) {
      const internal::Kinematics k = motion.At(span * (i + 0.5) / kPoints);
      sum += k.x + k.v;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * kPoints);
}

void ContactEvaluation(benchmark::State& state) {
  const Model model = bench::PaperModel(DampingLaw::kNonlinear, 0.5);
  const internal::ContactConstants constants(model);
  const internal::ContactMotion motion(model, constants, +1, 1.0, model.half_backlash_m, 0.05,
                                       /*tau0=*/0.0);
  Evaluate(state, motion, 2e-4);
}

void FreeFlightEvaluation(benchmark::State& state, DampingLaw law) {
  const Model model = bench::PaperModel(law, 0.5);
  const internal::FreeFlightMotion motion(model, 1.0, model.half_backlash_m, -0.05, /*tau0=*/0.0);
  Evaluate(state, motion, 2e-3);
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
    for (DampingLaw law : bench::kPaperLaws) {
      for (double alpha : bench::kPaperAlphas) {
        const std::string name = "BM_PaperCase/" + std::string(ToString(solver)) + "/" +
                                 std::string(ToString(law)) + "/" + bench::AlphaName(alpha);
        benchmark::RegisterBenchmark(name.c_str(), PaperCase, solver, CvodeMethod::kAdams, law,
                                     alpha, /*envelopes=*/false)
            ->Unit(benchmark::kMillisecond);
        // CVODE reports every critical point anyway (its root functions): exact only.
        if (solver != SolverKind::kExact) continue;
        benchmark::RegisterBenchmark(("BM_PaperCaseWithEnvelopes" + name.substr(12)).c_str(),
                                     PaperCase, solver, CvodeMethod::kAdams, law, alpha,
                                     /*envelopes=*/true)
            ->Unit(benchmark::kMillisecond);
      }
    }
  }
  // CVODE's other family at the same tolerances, beside the default Adams rows.
  for (DampingLaw law : bench::kPaperLaws) {
    for (double alpha : bench::kPaperAlphas) {
      const std::string name = "BM_PaperCase/cvode_bdf/" + std::string(ToString(law)) + "/" +
                               bench::AlphaName(alpha);
      benchmark::RegisterBenchmark(name.c_str(), PaperCase, SolverKind::kCvode, CvodeMethod::kBdf,
                                   law, alpha, /*envelopes=*/false)
          ->Unit(benchmark::kMillisecond);
    }
  }
  benchmark::RegisterBenchmark("BM_Evaluation/contact", ContactEvaluation);
  for (DampingLaw law : bench::kPaperLaws) {
    const std::string name = "BM_Evaluation/free_flight/" + std::string(ToString(law));
    benchmark::RegisterBenchmark(name.c_str(), FreeFlightEvaluation, law);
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

int main(int argc, char** argv) {
  constexpr const char* kPeerOrbits = "--peer-orbits=";
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], kPeerOrbits, std::strlen(kPeerOrbits)) == 0) {
      // 2048 samples per period: the steady-state default, 24 us apart at 20 Hz.
      return gearrattle::core::bench::WritePeerOrbits(argv[i] + std::strlen(kPeerOrbits), 2048);
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
