// Period-k detection of the stroboscopic map.
#include <gtest/gtest.h>

#include <cmath>

#include "gearrattle/simulate.h"
#include "gearrattle/steady_state.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

// A subharmonic found by scanning frequency (GSND, alpha 0.3): a period-2 orbit.
TEST(SteadyState, DetectsAPeriodTwoOrbitAndItRepeatsEveryTwoPeriods) {
  const Model model = testing::PaperModel(0.3, DampingLaw::kNonlinear, 1627.4);
  SteadyStateOptions options;
  options.keep_orbit_samples = false;
  const SteadyStateResult r = SolveSteadyState(model, options);
  ASSERT_TRUE(r.converged()) << r.BriefReport();
  ASSERT_EQ(r.multiplicity, 2);
  ASSERT_EQ(r.poincare_points.size(), 2u);
  // Genuinely two points (micrometres apart, not a slowly converging period-1 orbit).
  EXPECT_GT(std::abs(r.poincare_points[0].x_m - r.poincare_points[1].x_m), 1e-9);
  EXPECT_EQ(r.metrics.duration_s, 2 * model.Period());

  // Independent check with Simulate: two periods from the first point return to it and
  // one period leads to the second (to the map's 1e-17 m tolerance, with margin).
  SimulationOptions sim;
  sim.initial_state = r.poincare_points[0];
  sim.t_end_s = model.Period();
  CollectingSink sink;
  const SimulationSummary one = Simulate(model, sim, &sink);
  EXPECT_NEAR(one.final_state.x_m, r.poincare_points[1].x_m, 1e-15);
  sim.t_end_s = 2 * model.Period();
  const SimulationSummary two = Simulate(model, sim, &sink);
  EXPECT_NEAR(two.final_state.x_m, r.poincare_points[0].x_m, 1e-15);
}

// Above resonance the approach to a period-1 orbit alternates (multiplier near -1);
// that must not be mistaken for a period-2 orbit.
TEST(SteadyState, DoesNotMistakeAnAlternatingApproachForASubharmonic) {
  const Model model = testing::PaperModel(0.3, DampingLaw::kNonlinear, 13242.4);
  SteadyStateOptions options;
  options.keep_orbit_samples = false;
  const SteadyStateResult r = SolveSteadyState(model, options);
  ASSERT_TRUE(r.converged());
  EXPECT_EQ(r.metrics.status, ImpactStatus::kNonImpact);
  EXPECT_EQ(r.multiplicity, 1);
}

TEST(SteadyState, DefaultToleranceDependsOnTheSolver) {
  SteadyStateOptions options;
  EXPECT_EQ(options.EffectiveTolerance(), 1e-17);
  options.solver.kind = SolverKind::kCvode;
  EXPECT_EQ(options.EffectiveTolerance(), 1e-13);
  options.x_tolerance_m = 1e-12;
  EXPECT_EQ(options.EffectiveTolerance(), 1e-12);
}

}  // namespace
}  // namespace gearrattle::core
