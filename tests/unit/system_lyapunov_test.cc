// The Lyapunov spectrum of systems (all 2N exponents): against the gear-pair engine's
// exponents for a gear pair written as a system (N = 1), against the Floquet rates of a
// periodic orbit of NLvib's two-DOF oscillator, and the sum of the exponents against the
// mean rate of ln|det| (the damping-trace identity).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "gearrattle/lyapunov.h"
#include "gearrattle/system_lyapunov.h"
#include "gearrattle/system_steady_state.h"
#include "system_test_models.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

SystemLyapunovResult SystemExponents(const SystemModel& system, int periods,
                                     int transient = 1000) {
  SystemLyapunovOptions options;
  options.periods = periods;
  options.transient_periods = transient;
  return ComputeSystemLyapunov(system, options);
}

// GSND at 1 kHz: a periodic attractor (alpha 0.5: the sequence there is period 1) and a
// chaotic one (alpha 0.3, docs/dynamics.md's table).
TEST(SystemLyapunov, AGearPairAsASystemHasTheGearPairsExponents) {
  for (const double alpha : {0.5, 0.3}) {
    SCOPED_TRACE("alpha " + std::to_string(alpha));
    const Model model = testing::PaperModel(alpha, DampingLaw::kNonlinear, 1000.0);
    LyapunovOptions pair_options;
    pair_options.periods = 4000;
    const LyapunovResult pair = ComputeLyapunov(model, pair_options);
    const SystemLyapunovResult system = SystemExponents(GearPairAsSystem(model), 4000);
    ASSERT_EQ(system.outcome, RunOutcome::kCompleted) << system.message;
    ASSERT_EQ(system.exponents.size(), 2u);
    EXPECT_EQ(system.verdict, pair.verdict);
    EXPECT_EQ(system.multiplicity, pair.multiplicity);
    for (int i = 0; i < 2; ++i) {
      // A periodic attractor: the same per-period maps (equal to ~1e-12 b, the engines'
      // agreement) averaged the same way, so the rates agree far below their own
      // uncertainty; 1e-6 relative leaves room for the different QR of the two codes.
      // A chaotic one: the two orbits separate after a few dozen periods (that is
      // chaos), so only the averages agree, within their stated uncertainties (3 of
      // each, the verdict's factor).
      const double tolerance = pair.verdict == AttractorVerdict::kPeriodic
                                   ? 1e-6 * std::abs(pair.exponents[i])
                                   : 3.0 * (pair.uncertainty[i] + system.uncertainty[i]);
      EXPECT_NEAR(system.exponents[i], pair.exponents[i], tolerance) << "exponent " << i;
      std::printf("[ measured ] alpha %.1f lambda_%d system %.6e pair %.6e (+- %.1e)\n", alpha,
                  i + 1, system.exponents[i], pair.exponents[i], pair.uncertainty[i]);
    }
  }
}

// A stable periodic orbit (W = 0.66 rad/s: it hits the stop once a period, from rest):
// lambda_i = ln|mu_i| / (k T), and their sum the mean rate of ln|det M|.
TEST(SystemLyapunov, ExponentsOfAPeriodicOrbitAreItsFloquetRates) {
  const SystemModel system = Nlvib(0.66);
  const SystemSteadyResult orbit = SolveSystemSteadyState(system, SystemSteadyOptions{});
  ASSERT_TRUE(orbit.converged()) << orbit.message;
  ASSERT_TRUE(orbit.floquet.stable);
  SystemLyapunovOptions options;
  options.initial_q = {orbit.strobe_states.back()[0], orbit.strobe_states.back()[1]};
  options.initial_v = {orbit.strobe_states.back()[2], orbit.strobe_states.back()[3]};
  options.transient_periods = 0;  // on the orbit already
  options.periods = 2000;
  const SystemLyapunovResult r = ComputeSystemLyapunov(system, options);
  ASSERT_EQ(r.outcome, RunOutcome::kCompleted) << r.message;
  EXPECT_EQ(r.verdict, AttractorVerdict::kPeriodic);
  EXPECT_EQ(r.multiplicity, orbit.multiplicity);
  const double duration = orbit.duration_s;
  std::vector<double> rates;
  for (const SystemMultiplier& mu : orbit.floquet.multipliers) rates.push_back(mu.log_modulus / duration);
  std::sort(rates.rbegin(), rates.rend());
  ASSERT_EQ(r.exponents.size(), 4u);
  double sum = 0.0;
  for (int i = 0; i < 4; ++i) {
    // QR on the powers of one monodromy converges to its log-moduli like
    // ln(cond of its eigenvectors) / (periods T): ~1e-4 1/s over 2000 periods of 9.5 s
    // here; 2e-3 1/s is that with margin, a tenth of the smallest rate's size.
    EXPECT_NEAR(r.exponents[i], rates[i], 2e-3) << "exponent " << i;
    sum += r.exponents[i];
  }
  // The sum is exact each period (ln|det| of the period map, the same on every period of
  // the orbit): round-off of 2000 sums.
  EXPECT_NEAR(sum, orbit.floquet.log_determinant / duration,
              1e-9 * std::abs(orbit.floquet.log_determinant / duration));
  std::printf("[ measured ] NLvib W 0.66: sum %.12e, ln det / T %.12e; lambda_1 %.6e vs %.6e\n",
              sum, orbit.floquet.log_determinant / duration, r.exponents[0], rates[0]);
}

TEST(SystemLyapunov, NamesBadOptions) {
  SystemLyapunovOptions options;
  options.periods = 1;
  options.initial_q = {0.0};
  try {
    ComputeSystemLyapunov(Nlvib(0.66), options);
    FAIL() << "accepted periods = 1 and one initial q for two coordinates";
  } catch (const InvalidInputError& error) {
    std::vector<std::string> fields;
    for (const FieldViolation& v : error.violations()) fields.push_back(v.field);
    EXPECT_NE(std::find(fields.begin(), fields.end(), "options.periods"), fields.end());
    EXPECT_NE(std::find(fields.begin(), fields.end(), "system.initial_state.q"), fields.end());
  }
}

}  // namespace
}  // namespace gearrattle::core
