// A period of the exact solver walked as the orbit (WalkOrbit: samples, turning points,
// tangent, powers) ends where the same period advanced plainly ends, to the bit. The
// steady state relies on it: it walks the period that is likely to be its last as the
// orbit (OrbitForecast in steady_state.cc), and the strobe points that the period test
// compares, at a tolerance near their rounding, must be those of plain iteration (a
// period count that moved with the orbit pass's rounding was seen: 3 -> 2 periods for
// tests/data/public_reference.json's f50_nonlinear_a0.5 when the walked period's arcs
// ended at searches of their own). Checked along the transient from rest, period by
// period, for the paper's six cases, at 50 Hz, with engine orders, and with a mesh
// stiffness wave.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "gearrattle/model.h"
#include "gearrattle/steady_state.h"
#include "orbit_pass.h"
#include "propagator.h"
#include "test_support.h"

namespace gearrattle::core::internal {
namespace {

using Case = testing::NamedModel;

std::vector<Case> Cases() { return testing::ExactSolverModels(); }

TEST(WalkedPeriod, EndsWhereThePlainPeriodEndsToTheBit) {
  constexpr int kPeriods = 6;  // the transient from rest and the settled orbit
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name);
    const Model& model = c.model;
    auto plain = MakeExactPropagator(model);
    auto walking = MakeExactPropagator(model);
    const State rest{};
    PhaseState phase{rest, InitialRegion(model, rest, model.phase_rad)};
    int switches = 0;
    for (int n = 0; n < kPeriods; ++n) {
      // With the envelopes every critical point is searched, without them only those
      // that could matter (CriticalPointsCouldMatter): neither may move a switch.
      PhaseState walked[2] = {phase, phase};
      SteadyStateResult orbit[2];
      for (int envelopes = 0; envelopes < 2; ++envelopes) {
        ASSERT_EQ(WalkOrbit(model, walking.get(), 1,
                            {.samples_per_period = 2048, .keep_samples = false,
                             .with_floquet = true, .with_envelopes = envelopes == 1},
                            &walked[envelopes], &orbit[envelopes], nullptr),
                  RunOutcome::kCompleted);
      }
      ASSERT_EQ(plain->Advance(n, 0.0, model.Period(), &phase, nullptr, nullptr),
                RunOutcome::kCompleted);
      for (const PhaseState& w : walked) {
        EXPECT_EQ(w.state.x_m, phase.state.x_m) << "period " << n;
        EXPECT_EQ(w.state.v_m_s, phase.state.v_m_s) << "period " << n;
        EXPECT_EQ(w.region, phase.region) << "period " << n;
      }
      switches += static_cast<int>(orbit[0].orbit_events.size());
    }
    // Cases in permanent contact switch only on the way in from rest.
    EXPECT_GT(switches, 0) << "no switch: the arcs' ends were never searched";
  }
}

// The orbit a steady state keeps from its walked period (x_(n-1) to x_n) is the one a walk
// from the strobe point x_n gives, to the strobe tolerance: the same contacts, extrema
// within 1e-9 b (check's bound on x; the two starts are within 1e-17 m = 2e-13 b of each
// other, and the paper's orbits contract), accelerations and powers within 1e-6
// relative (check's bound on a: a cancels ~4 digits near the switches), the multipliers
// within 1e-9 of the largest.
TEST(WalkedPeriod, TheKeptOrbitIsTheOrbitFromTheStrobePoint) {
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name);
    const Model& model = c.model;
    SteadyStateOptions options;
    options.keep_orbit_samples = false;
    const SteadyStateResult kept = SolveSteadyState(model, options);
    ASSERT_TRUE(kept.converged()) << kept.BriefReport();
    if (kept.multiplicity != 1) continue;
    auto propagator = MakeExactPropagator(model);
    const State& strobe = kept.poincare_points.back();
    PhaseState phase{strobe, InitialRegion(model, strobe, model.phase_rad)};
    SteadyStateResult fresh;
    ASSERT_EQ(WalkOrbit(model, propagator.get(), 1,
                        {.samples_per_period = options.samples_per_period}, &phase, &fresh,
                        nullptr),
              RunOutcome::kCompleted);
    const OrbitMetrics& a = kept.metrics;
    const OrbitMetrics& b = fresh.metrics;
    const double half_backlash = model.half_backlash_m;
    EXPECT_EQ(a.entries_driving, b.entries_driving);
    EXPECT_EQ(a.entries_driven, b.entries_driven);
    EXPECT_NEAR(a.x_max_m, b.x_max_m, 1e-9 * half_backlash);
    EXPECT_NEAR(a.x_min_m, b.x_min_m, 1e-9 * half_backlash);
    EXPECT_NEAR(a.a_max_m_s2, b.a_max_m_s2, 1e-6 * std::abs(b.a_max_m_s2));
    EXPECT_NEAR(a.a_min_m_s2, b.a_min_m_s2, 1e-6 * std::abs(b.a_min_m_s2));
    EXPECT_NEAR(a.input_power_w, b.input_power_w, 1e-6 * std::abs(b.input_power_w) + 1e-12);
    const double largest = std::abs(fresh.floquet.multipliers[0].re) +
                           std::abs(fresh.floquet.multipliers[0].im);
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(kept.floquet.multipliers[i].re, fresh.floquet.multipliers[i].re, 1e-9 * largest);
      EXPECT_NEAR(kept.floquet.multipliers[i].im, fresh.floquet.multipliers[i].im, 1e-9 * largest);
    }
  }
}

}  // namespace
}  // namespace gearrattle::core::internal
