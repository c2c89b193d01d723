// Lyapunov exponents from the exact tangent map, against the identities they must obey
// and against the Floquet multipliers of the periodic orbits they settle on.
#include <gtest/gtest.h>

#include <cmath>

#include "gearrattle/lyapunov.h"
#include "gearrattle/steady_state.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

LyapunovResult Exponents(const Model& model, int periods = 10000) {
  LyapunovOptions options;
  options.periods = periods;
  options.transient_periods = 1000;
  return ComputeLyapunov(model, options);
}

// GSND along the load ratio at 1000 Hz: periodic, subharmonic and chaotic attractors.
constexpr double kLoadRatios[] = {0.1, 0.3, 0.5, 0.75, 0.9, 0.95, 1.2};

// ln|det J| per period is -(c/m) times the time in contact (GSND), whatever the
// attractor: the sum of the exponents is the mean of that, exactly, at any N.
TEST(Lyapunov, SumOfExponentsIsTheContactDampingRateUnderGsnd) {
  for (double alpha : kLoadRatios) {
    const Model model = testing::PaperModel(alpha, DampingLaw::kNonlinear, 1000.0);
    const LyapunovResult r = Exponents(model, 2000);
    ASSERT_EQ(r.outcome, RunOutcome::kCompleted);
    const double expected = -(model.damping_n_s_per_m / model.mass_kg) * r.contact_fraction;
    // Both sides sum the same per-period quantities (closed-form determinants and exact
    // arc times) in a different order: round-off, ~1e-13 relative over 2000 periods.
    EXPECT_NEAR(r.exponents[0] + r.exponents[1], expected, 1e-10 * std::abs(expected))
        << "alpha " << alpha;
    EXPECT_GT(r.contact_fraction, 0.0);
    EXPECT_LE(r.contact_fraction, 1.0);
  }
}

TEST(Lyapunov, SumOfExponentsIsTheFullDampingRateUnderGsld) {
  const Model model = testing::PaperModel(0.3, DampingLaw::kLinear, 1000.0);
  const LyapunovResult r = Exponents(model, 2000);
  const double expected = -(model.damping_n_s_per_m / model.mass_kg);
  EXPECT_NEAR(r.exponents[0] + r.exponents[1], expected, 1e-10 * std::abs(expected));
}

// On a periodic attractor lambda_i = ln|mu_i| / (k T), mu the multipliers of the
// steady state's monodromy.
TEST(Lyapunov, ExponentsOfAPeriodicAttractorAreItsFloquetRates) {
  int periodic = 0;
  for (double alpha : kLoadRatios) {
    const Model model = testing::PaperModel(alpha, DampingLaw::kNonlinear, 1000.0);
    const LyapunovResult r = Exponents(model);
    if (r.verdict != AttractorVerdict::kPeriodic) continue;
    ++periodic;
    SteadyStateOptions steady;
    steady.keep_orbit_samples = false;
    const SteadyStateResult orbit = SolveSteadyState(model, steady);
    ASSERT_TRUE(orbit.converged()) << "alpha " << alpha;
    ASSERT_EQ(orbit.multiplicity, r.multiplicity) << "alpha " << alpha;
    const double kT = orbit.multiplicity * model.Period();
    // The QR average converges like (bounded stretching of the frame's direction) / time:
    // within 20 e-foldings over the 10^4 periods (2 /s here, 0.2 % of the rates).
    const double tolerance = 20.0 / (r.periods_averaged * model.Period());
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(r.exponents[i], orbit.floquet.multipliers[i].log_modulus / kT, tolerance)
          << "exponent " << i << ", alpha " << alpha;
    }
    EXPECT_LT(r.exponents[0], 0.0);
  }
  EXPECT_GE(periodic, 4);
}

// Where the steady state finds no period-k repetition within its 2000 periods, the
// exponents tell why: a positive largest exponent (~1 e-folding per period here).
TEST(Lyapunov, NonConvergingSteadyStatesAtOneKilohertzAreChaotic) {
  for (double alpha : {0.3, 0.8}) {
    const Model model = testing::PaperModel(alpha, DampingLaw::kNonlinear, 1000.0);
    SteadyStateOptions steady;
    steady.keep_orbit_samples = false;
    ASSERT_FALSE(SolveSteadyState(model, steady).converged());
    const LyapunovResult r = Exponents(model);
    EXPECT_EQ(r.verdict, AttractorVerdict::kChaotic) << "alpha " << alpha;
    EXPECT_GT(r.exponents[0] * model.Period(), 0.1);
    EXPECT_LT(r.uncertainty[0], 0.1 * r.exponents[0]);
    EXPECT_EQ(r.multiplicity, 0);
  }
}

TEST(Lyapunov, KeepsTheLastStrobePointsAndTheFinalState) {
  const Model model = testing::PaperModel(0.9, DampingLaw::kNonlinear, 1000.0);  // period 2
  LyapunovOptions options;
  options.periods = 400;
  options.strobe_points = 6;
  const LyapunovResult r = ComputeLyapunov(model, options);
  ASSERT_EQ(r.verdict, AttractorVerdict::kPeriodic);
  ASSERT_EQ(r.multiplicity, 2);
  ASSERT_EQ(r.strobe_points.size(), 6u);
  EXPECT_EQ(r.strobe_points.back().x_m, r.final_state.x_m);
  // Period 2: every other point repeats (to the 1e-17 m repetition test), neighbours
  // do not.
  EXPECT_NEAR(r.strobe_points[5].x_m, r.strobe_points[3].x_m, 1e-16);
  EXPECT_GT(std::abs(r.strobe_points[5].x_m - r.strobe_points[4].x_m), 1e-9);
}

TEST(Lyapunov, RejectsTooFewPeriodsAndNamesTheField) {
  LyapunovOptions options;
  options.periods = 1;
  try {
    ComputeLyapunov(testing::PaperModel(0.5, DampingLaw::kNonlinear), options);
    FAIL() << "no error";
  } catch (const InvalidInputError& e) {
    ASSERT_EQ(e.violations().size(), 1u);
    EXPECT_EQ(e.violations()[0].field, "options.periods");
  }
}

}  // namespace
}  // namespace gearrattle::core
