// Period-k detection of the stroboscopic map.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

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

// A period-2 orbit approached with a slowly decaying negative multiplier (-0.68): the
// 4-period test passes before the 2-period one (x_n - x_(n-4) shrinks by 1 - mu^2, x_n -
// x_(n-2) by 1 - mu), and both solvers reported period 4 before issue 24. The reported
// period is the smallest: 2, whose two strobe points are distinct (micrometres apart),
// and the multipliers are those of 2 periods, mu and a fast one.
TEST(SteadyState, ReportsTheSmallestPeriodWhenAMultipleOfItRepeatsFirst) {
  LoadingSpec loading;
  loading.load_ratio = 0.636;
  loading.frequency_hz = 529.24;
  loading.harmonics = {{3, 199.815, -3.1127}, {4, 91.277, 0.9726}, {6, 258.26, 0.3221}};
  const Model model = ResolveModel(GearPairSpec{}, loading, DampingLaw::kNonlinear).model;
  for (SolverKind solver : {SolverKind::kExact, SolverKind::kCvode}) {
    SCOPED_TRACE(std::string(ToString(solver)));
    SteadyStateOptions options;
    options.solver.kind = solver;
    options.keep_orbit_samples = false;
    const SteadyStateResult r = SolveSteadyState(model, options);
    ASSERT_TRUE(r.converged()) << r.BriefReport();
    EXPECT_EQ(r.multiplicity, 2);
    ASSERT_EQ(r.poincare_points.size(), 2u);
    EXPECT_GT(std::abs(r.poincare_points[0].x_m - r.poincare_points[1].x_m), 1e-7);
    // -0.6786 with the exact solver, -0.6786 with CVODE: one multiplier of the 2-period
    // map, not its square (0.46, that of 4 periods).
    EXPECT_NEAR(r.floquet.multipliers[0].re, -0.6786, 1e-3);
  }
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
