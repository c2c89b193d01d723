// libFuzzer target: the solvers (exact and CVODE, both damping laws) on parameter sets
// the fuzz bytes pick from inside the validated ranges, through the public core API.
//
// The bytes are mapped (FuzzedDataProvider) to a gear pair, a loading, an initial state
// and a run; a set that core rejects is skipped (rejection is the other target's job).
// For every accepted set:
//  - Simulate over a few periods and SolveSteadyState with a small period budget run
//    under a watchdog that cancels them after kWorkBudget; a call that has not returned
//    kReturnSlack after the cancel is a hang;
//  - every sample, event, final state and metric of a completed run is finite;
//  - the sample count is the one the options ask for.
// Anything else aborts with the input that caused it.
#include <fuzzer/FuzzedDataProvider.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>

#include "gearrattle/cancellation.h"
#include "gearrattle/gear_pair.h"
#include "gearrattle/model.h"
#include "gearrattle/simulate.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/trajectory.h"

namespace {

namespace core = gearrattle::core;
using Clock = std::chrono::steady_clock;

// Solver work allowed per call before the watchdog cancels it. Generous for ASan, which
// slows the solvers about 3x: the slowest paper case on CVODE takes about 37 ms per
// steady state in a release build (docs/performance.md).
constexpr auto kWorkBudget = std::chrono::milliseconds(1000);
// How long after the cancel a call may take to return: the solvers poll the token at
// least once per period and per CVODE step, so anything near a second is a hang.
constexpr auto kReturnSlack = std::chrono::milliseconds(1000);

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "fuzz_solvers: %s\n", what.c_str());
  std::abort();
}

void RequireFinite(double value, const char* what) {
  if (!std::isfinite(value)) Fail(std::string("non-finite ") + what);
}

// Cancels its token after a budget unless destroyed first.
class Watchdog {
 public:
  explicit Watchdog(core::CancellationToken* token)
      : start_(Clock::now()), thread_([this, token] {
          std::unique_lock<std::mutex> lock(mutex_);
          if (!done_cv_.wait_for(lock, kWorkBudget, [this] { return done_; })) {
            token->Cancel();
          }
        }) {}
  ~Watchdog() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    done_cv_.notify_one();
    thread_.join();
  }
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

  void CheckReturnedInTime(const char* call) const {
    if (Clock::now() - start_ > kWorkBudget + kReturnSlack) {
      Fail(std::string(call) + " did not return within its budget after the cancel");
    }
  }

 private:
  Clock::time_point start_;
  std::mutex mutex_;
  std::condition_variable done_cv_;
  bool done_ = false;
  std::thread thread_;
};

class FiniteSink : public core::TrajectorySink {
 public:
  void OnSamples(const core::SampleBlock& block) override {
    for (std::size_t i = 0; i < block.size(); ++i) {
      RequireFinite(block.t_s[i], "sample time");
      RequireFinite(block.x_m[i], "sample x");
      RequireFinite(block.v_m_s[i], "sample v");
      RequireFinite(block.a_m_s2[i], "sample a");
      RequireFinite(block.damping_force_n[i], "sample damping force");
      RequireFinite(block.stiffness_force_n[i], "sample stiffness force");
    }
    samples += block.size();
  }
  void OnContactEvent(const core::ContactEvent& event) override {
    RequireFinite(event.t_s, "event time");
    RequireFinite(event.v_m_s, "event velocity");
  }
  std::size_t samples = 0;
};

// A value spread evenly in log10 between the bounds.
double LogUniform(FuzzedDataProvider* fuzz, double low, double high) {
  return std::pow(10.0, fuzz->ConsumeFloatingPointInRange(std::log10(low), std::log10(high)));
}

struct Case {
  core::GearPairSpec gear_pair;
  core::LoadingSpec loading;
  core::DampingLaw damping_law = core::DampingLaw::kNonlinear;
  core::SolverOptions solver;
  core::State initial_state;
  int periods = 1;
  int samples_per_period = 16;
  int max_periods = 2;
};

// Ranges: the validated ones, narrowed where an extreme only adds work and no new
// path (10^5 teeth or 1e-20 tolerances). The frequency is drawn as a ratio to the
// natural frequency so that every regime (quasi-static to far above resonance) shows.
Case Draw(FuzzedDataProvider* fuzz) {
  Case c;
  core::GearPairSpec& g = c.gear_pair;
  g.pinion_teeth = fuzz->ConsumeIntegralInRange(5, 200);
  g.gear_teeth = fuzz->ConsumeIntegralInRange(5, 200);
  g.module_mm = LogUniform(fuzz, 0.1, 20.0);
  g.pressure_angle_deg = fuzz->ConsumeFloatingPointInRange(0.0, 60.0);
  g.pinion_inertia_kg_m2 = LogUniform(fuzz, 1e-7, 1e-1);
  g.gear_inertia_kg_m2 = LogUniform(fuzz, 1e-7, 1e-1);
  g.half_backlash_m = LogUniform(fuzz, 1e-7, 1e-3);
  g.mesh_stiffness_n_per_m = LogUniform(fuzz, 1e5, 1e10);
  // One input in eight undamped (no steady state: the period budget ends it), the rest
  // lightly to heavily damped, up to just below critical.
  g.damping_ratio = fuzz->ConsumeIntegralInRange(0, 7) == 7
                        ? 0.0
                        : LogUniform(fuzz, 1e-3, 0.999);

  core::LoadingSpec& l = c.loading;
  const double sign = fuzz->ConsumeBool() ? 1.0 : -1.0;
  l.mean_force_n = sign * LogUniform(fuzz, 1e-2, 1e4);
  switch (fuzz->ConsumeIntegralInRange(0, 2)) {
    case 0: l.load_ratio = sign * LogUniform(fuzz, 1e-3, 1e3); break;
    case 1: l.force_amplitude_n = LogUniform(fuzz, 1e-2, 1e4); break;
    default:
      l.torques = core::TorqueLoading{fuzz->ConsumeFloatingPointInRange(-100.0, 100.0),
                                      fuzz->ConsumeFloatingPointInRange(-100.0, 100.0),
                                      fuzz->ConsumeFloatingPointInRange(-100.0, 100.0),
                                      fuzz->ConsumeFloatingPointInRange(-100.0, 100.0)};
  }
  l.phase_rad = fuzz->ConsumeFloatingPointInRange(-10.0, 10.0);
  c.damping_law = fuzz->ConsumeBool() ? core::DampingLaw::kLinear : core::DampingLaw::kNonlinear;
  // CVODE is about 30x slower; one input in four keeps the target fast.
  if (fuzz->ConsumeIntegralInRange(0, 3) == 3) {
    c.solver.kind = core::SolverKind::kCvode;
    c.solver.cvode.method = fuzz->ConsumeBool() ? core::CvodeMethod::kBdf : core::CvodeMethod::kAdams;
    c.solver.cvode.relative_tolerance = LogUniform(fuzz, 1e-12, 1e-4);
    c.solver.cvode.absolute_tolerance_m = LogUniform(fuzz, 1e-18, 1e-9);
  }
  c.periods = fuzz->ConsumeIntegralInRange(1, 4);
  c.samples_per_period = fuzz->ConsumeIntegralInRange(1, 64);
  c.max_periods = fuzz->ConsumeIntegralInRange(2, 40);
  // w / w_n. Below 1e-2 a forcing period holds hundreds of natural periods, each with
  // its switches: valid, but an input then costs the whole work budget and the fuzzer
  // learns nothing in that time (the budget itself is what such inputs would test).
  const double frequency_ratio = LogUniform(fuzz, 1e-2, 1e2);
  // The initial state in units of b and b w_n: both contact sides and free flight.
  const double x_in_b = fuzz->ConsumeFloatingPointInRange(-4.0, 4.0);
  const double v_in_b_wn = fuzz->ConsumeFloatingPointInRange(-4.0, 4.0);

  // w_n needs the resolved mass; resolve once at 1 Hz to get it, then set the frequency.
  l.frequency_hz = 1.0;
  try {
    const core::Model probe = core::ResolveModel(g, l, c.damping_law).model;
    const double wn = probe.NaturalFrequency();
    l.frequency_hz = frequency_ratio * wn / (2.0 * 3.14159265358979323846);
    c.initial_state = {x_in_b * g.half_backlash_m, v_in_b_wn * g.half_backlash_m * wn};
  } catch (const core::InvalidInputError&) {
    // Left invalid: the caller's ResolveModel rejects it again and the input is skipped.
  }
  return c;
}

void CheckMetrics(const core::OrbitMetrics& m) {
  const double values[] = {m.duration_s, m.fraction_driving_contact, m.fraction_free_flight,
                           m.fraction_driven_contact, m.x_max_m, m.x_min_m, m.a_max_m_s2,
                           m.a_min_m_s2, m.x_rms_m, m.a_rms_m_s2, m.peak_damping_force_n,
                           m.peak_stiffness_force_n};
  for (double value : values) RequireFinite(value, "orbit metric");
  for (double v : m.impact_velocities_driving_m_s) RequireFinite(v, "impact velocity");
  for (double v : m.impact_velocities_driven_m_s) RequireFinite(v, "impact velocity");
  for (const core::Extremum& e : m.x_envelope) RequireFinite(e.value, "x envelope");
  for (const core::Extremum& e : m.a_envelope) RequireFinite(e.value, "a envelope");
  if (m.x_min_m > m.x_max_m) Fail("x_min above x_max");
}

void RunSimulation(const core::Model& model, const Case& c) {
  core::SimulationOptions options;
  options.solver = c.solver;
  options.initial_state = c.initial_state;
  options.t_end_s = c.periods * model.Period();
  options.sample_dt_s = model.Period() / c.samples_per_period;
  options.block_size = 97;  // odd, so that block boundaries fall anywhere
  FiniteSink sink;
  core::CancellationToken token;
  core::SimulationSummary summary;
  {
    Watchdog watchdog(&token);
    summary = core::Simulate(model, options, &sink, &token);
    watchdog.CheckReturnedInTime("Simulate");
  }
  if (summary.outcome != core::RunOutcome::kCompleted) return;
  RequireFinite(summary.final_state.x_m, "final x");
  RequireFinite(summary.final_state.v_m_s, "final v");
  // k dt <= t_end for k = 0 .. periods * samples_per_period; rounding of dt may drop
  // the last grid point, never add one.
  const auto grid = static_cast<std::size_t>(c.periods * c.samples_per_period + 1);
  if (sink.samples != grid && sink.samples != grid - 1) {
    Fail("Simulate wrote " + std::to_string(sink.samples) + " samples, expected " +
         std::to_string(grid));
  }
}

void RunSteadyState(const core::Model& model, const Case& c) {
  core::SteadyStateOptions options;
  options.solver = c.solver;
  options.initial_state = c.initial_state;
  options.max_periods = c.max_periods;
  options.max_multiplicity = 4;
  options.samples_per_period = c.samples_per_period;
  options.compute_envelopes = c.samples_per_period % 2 == 0;  // both paths, by the case
  if (c.solver.kind == core::SolverKind::kCvode) {
    options.x_tolerance_m = 1e-11;  // CVODE's per-period error; see steady_state.h
  }
  core::CancellationToken token;
  core::SteadyStateResult result;
  {
    Watchdog watchdog(&token);
    result = core::SolveSteadyState(model, options, &token);
    watchdog.CheckReturnedInTime("SolveSteadyState");
  }
  if (result.outcome == core::SteadyOutcome::kCancelled ||
      result.outcome == core::SteadyOutcome::kSolverFailure) {
    return;
  }
  for (const core::State& p : result.poincare_points) {
    RequireFinite(p.x_m, "strobe x");
    RequireFinite(p.v_m_s, "strobe v");
  }
  CheckMetrics(result.metrics);
  for (std::size_t i = 0; i < result.orbit.size(); ++i) {
    RequireFinite(result.orbit.x_m[i], "orbit x");
    RequireFinite(result.orbit.a_m_s2[i], "orbit a");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider fuzz(data, size);
  const Case c = Draw(&fuzz);
  core::Model model;
  try {
    model = core::ResolveModel(c.gear_pair, c.loading, c.damping_law).model;
  } catch (const core::InvalidInputError&) {
    return 0;  // outside the validated ranges after all (an r or zeta bound)
  }
  const bool simulate = fuzz.ConsumeBool();
  // GEARRATTLE_FUZZ_VERBOSE=1 with an input file: what the bytes meant and what it cost.
  static const bool verbose = std::getenv("GEARRATTLE_FUZZ_VERBOSE") != nullptr;
  if (verbose) {
    std::fprintf(stderr,
                 "%s %s %s: m %.17g kg, b %.17g m, k %.17g N/m, c %.17g N s/m, F_m %.17g N, "
                 "F_p %.17g N, w %.17g rad/s, phi %.17g; zeta %.3g, r %.3g; x0 %.17g m, "
                 "v0 %.17g m/s; %d periods, %d samples/period, max_periods %d, rtol %.17g, "
                 "atol %.17g\n",
                 simulate ? "simulate" : "steady",
                 c.solver.kind == core::SolverKind::kCvode ? "cvode" : "exact",
                 c.damping_law == core::DampingLaw::kLinear ? "linear" : "nonlinear",
                 model.mass_kg, model.half_backlash_m, model.stiffness_n_per_m,
                 model.damping_n_s_per_m, model.mean_force_n, model.force_amplitude_n,
                 model.omega_rad_s, model.phase_rad, model.DampingRatio(),
                 model.FrequencyRatio(), c.initial_state.x_m, c.initial_state.v_m_s, c.periods,
                 c.samples_per_period, c.max_periods, c.solver.cvode.relative_tolerance,
                 c.solver.cvode.absolute_tolerance_m);
  }
  const auto start = Clock::now();
  if (simulate) {
    RunSimulation(model, c);
  } else {
    RunSteadyState(model, c);
  }
  if (verbose) {
    std::fprintf(stderr, "  %.1f ms\n",
                 std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
  return 0;
}
