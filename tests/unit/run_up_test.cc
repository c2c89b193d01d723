// Run-ups (docs/rattle.md, "Run-ups"): the forcing frequency ramped linearly; as the ramp
// slows, the motion at the ramp's end tends to the steady state there; a ramp from f to f
// is the fixed-frequency motion; bad ramps are named.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gearrattle/simulate.h"
#include "gearrattle/steady_state.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

// The largest x over the last `periods` forcing periods of a run.
double LastMaximum(const SampleBlock& samples, double t_end, double window) {
  double largest = -HUGE_VAL;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (samples.t_s[i] >= t_end - window) largest = std::max(largest, samples.x_m[i]);
  }
  return largest;
}

// GSLD alpha 5 from 5,000 to 4,800 Hz: a single-branch region below the lower fold
// (continuation: 4,989 Hz), whose steady orbit has a well-defined amplitude. Run-ups of
// 0.2 s and 1.6 s (1,000 and 8,000 periods): the largest x over the last 20 periods lags
// the steady state at 4,800 Hz by an error linear in the ramp rate (measured 1.1e-4 at
// 1,000 Hz/s and 1.4e-5 at 125 Hz/s): the slower one at least 4 times closer (8 for a
// linear lag) and within 1e-4 (7 times its measured error).
TEST(RunUp, TendsToTheSteadyStateAsTheRampSlows) {
  const Model model = testing::PaperModel(5.0, DampingLaw::kLinear, 5000.0);
  const Model end = testing::PaperModel(5.0, DampingLaw::kLinear, 4800.0);
  SteadyStateOptions steady;
  steady.keep_orbit_samples = false;
  const SteadyStateResult target = SolveSteadyState(end, steady);
  ASSERT_TRUE(target.converged());
  double errors[2];
  const double durations[2] = {0.2, 1.6};
  for (int i = 0; i < 2; ++i) {
    SimulationOptions options;
    options.t_end_s = durations[i];
    options.sample_dt_s = 1.0 / (5000.0 * 64.0);
    options.ramp_to_frequency_hz = 4800.0;
    options.report_events = false;
    CollectingSink sink;
    const SimulationSummary summary = Simulate(model, options, &sink);
    ASSERT_EQ(summary.outcome, RunOutcome::kCompleted) << summary.message;
    const double x = LastMaximum(sink.samples, durations[i], 20.0 / 4800.0);
    errors[i] = std::abs(x - target.metrics.x_max_m) / target.metrics.x_max_m;
    std::printf("[ measured ] run-up over %.1f s: x_max %.6e m against %.6e m steady (%.2e)\n",
                durations[i], x, target.metrics.x_max_m, errors[i]);
  }
  EXPECT_GT(errors[0] / errors[1], 4.0);
  EXPECT_LT(errors[1], 1e-4);
}

// A ramp from f to f is the motion at f: the exact Simulate's samples, to CVODE's
// accuracy at its default tolerances (1e-6 of b over 20 periods with impacts).
TEST(RunUp, AFlatRampIsTheFixedFrequencyMotion) {
  const Model model = testing::PaperModel(0.5, DampingLaw::kNonlinear, 1000.0);
  SimulationOptions options;
  options.t_end_s = 0.02;
  options.sample_dt_s = 1e-5;
  CollectingSink exact;
  ASSERT_EQ(Simulate(model, options, &exact).outcome, RunOutcome::kCompleted);
  options.ramp_to_frequency_hz = 1000.0;
  CollectingSink ramp;
  const SimulationSummary summary = Simulate(model, options, &ramp);
  ASSERT_EQ(summary.outcome, RunOutcome::kCompleted);
  ASSERT_EQ(ramp.samples.size(), exact.samples.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < exact.samples.size(); ++i) {
    worst = std::max(worst, std::abs(ramp.samples.x_m[i] - exact.samples.x_m[i]));
  }
  EXPECT_LT(worst, 1e-6 * model.half_backlash_m);
  EXPECT_EQ(ramp.events.size(), exact.events.size());
  std::printf("[ measured ] flat ramp against the exact motion: %.1e b\n", worst / model.half_backlash_m);
}

TEST(RunUp, BadRampsAreNamed) {
  const Model model = testing::PaperModel(0.5, DampingLaw::kNonlinear, 1000.0);
  SimulationOptions options;
  options.t_end_s = 0.01;
  options.ramp_to_frequency_hz = -5.0;
  try {
    ValidateSimulation(model, options);
    FAIL() << "accepted";
  } catch (const InvalidInputError& e) {
    EXPECT_EQ(e.violations().front().field, "ramp_to_frequency_hz");
  }
}

}  // namespace
}  // namespace gearrattle::core
