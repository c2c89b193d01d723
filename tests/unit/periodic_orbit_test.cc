// Periodic orbits by shooting: Newton on P^k(z) = z converges to unstable orbits, which
// the stroboscopic iteration (steady states) can never reach.
#include <gtest/gtest.h>

#include <cmath>

#include "gearrattle/periodic_orbit.h"
#include "gearrattle/simulate.h"
#include "gearrattle/steady_state.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

// GSLD at alpha 5 and 5400 Hz lies between the folds of its resonance curve (about 4989
// and 5686 Hz): two stable orbits (found by up and down sweeps) and a saddle between.
constexpr double kFrequencyHz = 5400.0;
constexpr State kLowerStable{5.456102829e-05, 0.143641125};
constexpr State kUpperStable{4.300683033e-05, -0.1189006853};

Model BistableModel() { return testing::PaperModel(5.0, DampingLaw::kLinear, kFrequencyHz); }

State OnePeriodFrom(const Model& model, const State& z) {
  SimulationOptions sim;
  sim.initial_state = z;
  sim.t_end_s = model.Period();
  CollectingSink sink;
  return Simulate(model, sim, &sink).final_state;
}

TEST(PeriodicOrbit, ShootingFromBetweenTwoAttractorsFindsTheSaddleBetweenThem) {
  const Model model = BistableModel();
  ShootingOptions options;
  options.guess = {0.5 * (kLowerStable.x_m + kUpperStable.x_m),
                   0.5 * (kLowerStable.v_m_s + kUpperStable.v_m_s)};
  options.keep_orbit_samples = false;
  const SteadyStateResult r = FindPeriodicOrbit(model, options);
  ASSERT_TRUE(r.converged()) << r.BriefReport();
  EXPECT_EQ(r.multiplicity, 1);
  const State z = r.poincare_points.back();
  // A third orbit, far from both attractors (micrometres apart).
  EXPECT_GT(std::abs(z.x_m - kLowerStable.x_m), 1e-7);
  EXPECT_GT(std::abs(z.x_m - kUpperStable.x_m), 1e-7);
  // A saddle: one real multiplier outside the unit circle, one inside.
  EXPECT_FALSE(r.floquet.stable);
  EXPECT_EQ(r.floquet.multipliers[0].im, 0.0);
  EXPECT_GT(r.floquet.multipliers[0].re, 1.0);
  EXPECT_LT(std::abs(r.floquet.multipliers[1].re), 1.0);

  // Checked by the simulator, which knows nothing of shooting: one period from z comes
  // back to z (to the map's rounding, ~1e-19 m, with a wide margin for the simulator's
  // own sampling path).
  const State back = OnePeriodFrom(model, z);
  EXPECT_NEAR(back.x_m, z.x_m, 1e-15);
  EXPECT_NEAR(back.v_m_s, z.v_m_s, 1e-15 * model.NaturalFrequency());

  // And it repels: from 1e-9 b away the stroboscopic iteration leaves for an attractor.
  SteadyStateOptions steady;
  steady.keep_orbit_samples = false;
  steady.initial_state = {z.x_m + 1e-9 * model.half_backlash_m, z.v_m_s};
  const SteadyStateResult settled = SolveSteadyState(model, steady);
  ASSERT_TRUE(settled.converged());
  EXPECT_GT(std::abs(settled.poincare_points.back().x_m - z.x_m), 1e-7);
  EXPECT_TRUE(settled.floquet.stable);
}

TEST(PeriodicOrbit, ShootingFromAnAttractorReturnsItInOneOrTwoIterations) {
  const Model model = BistableModel();
  ShootingOptions options;
  options.guess = kLowerStable;  // rounded to 10 digits: Newton polishes the rest
  const SteadyStateResult r = FindPeriodicOrbit(model, options);
  ASSERT_TRUE(r.converged());
  EXPECT_LE(r.periods_to_converge, 2);
  EXPECT_TRUE(r.floquet.stable);
  // Relative 1e-9: the guess's own rounding (10 significant digits).
  EXPECT_NEAR(r.poincare_points.back().x_m, kLowerStable.x_m, 1e-9 * kLowerStable.x_m);
  // The orbit samples span the period and end where they start.
  ASSERT_EQ(r.orbit.size(), static_cast<std::size_t>(options.samples_per_period + 1));
}

TEST(PeriodicOrbit, FindsThePeriodOneOrbitThatASubharmonicBranchGrowsFrom) {
  // GSND alpha 0.5 at 3000 Hz: the attractor is period 2 and the period-1 orbit it
  // doubled from (at about 3068 Hz) is unstable, with a multiplier below -1.
  const Model model = testing::PaperModel(0.5, DampingLaw::kNonlinear, 3000.0);
  SteadyStateOptions steady;
  steady.keep_orbit_samples = false;
  const SteadyStateResult attractor = SolveSteadyState(model, steady);
  ASSERT_TRUE(attractor.converged());
  ASSERT_EQ(attractor.multiplicity, 2);

  ShootingOptions options;
  options.keep_orbit_samples = false;
  options.guess = {0.5 * (attractor.poincare_points[0].x_m + attractor.poincare_points[1].x_m),
                   0.5 * (attractor.poincare_points[0].v_m_s + attractor.poincare_points[1].v_m_s)};
  const SteadyStateResult r = FindPeriodicOrbit(model, options);
  ASSERT_TRUE(r.converged()) << r.BriefReport();
  EXPECT_EQ(r.multiplicity, 1);
  EXPECT_FALSE(r.floquet.stable);
  EXPECT_LT(r.floquet.multipliers[0].re, -1.0);
}

TEST(PeriodicOrbit, RejectsANonPositiveMultiplicity) {
  ShootingOptions options;
  options.multiplicity = 0;
  EXPECT_THROW(FindPeriodicOrbit(BistableModel(), options), InvalidInputError);
}

}  // namespace
}  // namespace gearrattle::core
