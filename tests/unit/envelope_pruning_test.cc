// Without the envelopes, the exact solver searches only the critical points that could
// set an extreme, a peak force or the grazing margin (OrbitObserver::
// CriticalPointsCouldMatter, ArcScanner::CandidateCouldMatter), and puts the contact arcs'
// searches off to the end of the period. That is a pruning, not an approximation: every
// metric must come out as it does with every critical point searched, to the bit, and the
// motion itself (switches, strobe states, multipliers) must not move at all. Checked on
// the paper's cases, across load ratios and frequencies (single- and double-sided
// impacts, permanent contact, near-grazing turning points), with engine orders, with a
// mesh stiffness wave, and over several periods of motion that does not repeat.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "gearrattle/model.h"
#include "gearrattle/steady_state.h"
#include "orbit_observer.h"
#include "propagator.h"
#include "test_support.h"

namespace gearrattle::core::internal {
namespace {

using Case = testing::NamedModel;

// At 20 Hz the motion is double-sided up to alpha 0.99 (the number of entries per side
// changes along the way), single-sided just below 1 and in permanent contact above it.
// Higher frequencies bring bounce trains and long free flights; at 1 kHz, alpha 0.3, the
// motion does not repeat (the averaged metrics' chaotic case).
std::vector<Case> Cases() {
  std::vector<Case> cases =
      testing::ExactSolverModels({0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.996, 1.05, 2.0});
  for (const DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    for (const double hz : {200.0, 1000.0, 3100.0}) {
      cases.push_back({std::string(ToString(law)) + " alpha 0.5 at " + std::to_string(hz) + " Hz",
                       testing::PaperModel(0.5, law, hz)});
    }
  }
  cases.push_back({"nonlinear alpha 0.3 at 1 kHz (chaotic)",
                   testing::PaperModel(0.3, DampingLaw::kNonlinear, 1000.0)});
  return cases;
}

// Every metric but the envelopes, compared to the bit.
void ExpectSameMetrics(const OrbitMetrics& a, const OrbitMetrics& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.entries_driving, b.entries_driving);
  EXPECT_EQ(a.entries_driven, b.entries_driven);
  EXPECT_EQ(a.impact_velocities_driving_m_s, b.impact_velocities_driving_m_s);
  EXPECT_EQ(a.impact_velocities_driven_m_s, b.impact_velocities_driven_m_s);
  EXPECT_EQ(a.fraction_driving_contact, b.fraction_driving_contact);
  EXPECT_EQ(a.fraction_free_flight, b.fraction_free_flight);
  EXPECT_EQ(a.fraction_driven_contact, b.fraction_driven_contact);
  EXPECT_EQ(a.x_max_m, b.x_max_m);
  EXPECT_EQ(a.x_min_m, b.x_min_m);
  EXPECT_EQ(a.a_max_m_s2, b.a_max_m_s2);
  EXPECT_EQ(a.a_min_m_s2, b.a_min_m_s2);
  EXPECT_EQ(a.t_x_max_s, b.t_x_max_s);
  EXPECT_EQ(a.t_x_min_s, b.t_x_min_s);
  EXPECT_EQ(a.t_a_max_s, b.t_a_max_s);
  EXPECT_EQ(a.t_a_min_s, b.t_a_min_s);
  EXPECT_EQ(a.x_rms_m, b.x_rms_m);
  EXPECT_EQ(a.a_rms_m_s2, b.a_rms_m_s2);
  EXPECT_EQ(a.grazing_margin_m, b.grazing_margin_m);
  EXPECT_EQ(a.peak_damping_force_n, b.peak_damping_force_n);
  EXPECT_EQ(a.peak_stiffness_force_n, b.peak_stiffness_force_n);
  EXPECT_EQ(a.impact_energy_rate_w, b.impact_energy_rate_w);
  EXPECT_EQ(a.input_power_w, b.input_power_w);
  EXPECT_EQ(a.dissipated_power_w, b.dissipated_power_w);
  EXPECT_EQ(a.rattle_index, b.rattle_index);
}

// Several periods from a state reached after a transient, watched by an observer that
// keeps every critical point and by one that keeps only those that matter; with the
// tangent (an orbit pass) and without it (an averaging batch).
TEST(EnvelopePruning, ObserverWithoutEnvelopesGetsTheSameMetricsAndMotion) {
  constexpr int kTransient = 3;
  constexpr int kWatched = 3;  // one observer over three periods: multi-period orbits too
  for (const Case& c : Cases()) {
    for (const bool tangent : {true, false}) {
      SCOPED_TRACE(c.name + (tangent ? "" : ", no tangent"));
      const Model& model = c.model;
      auto lead = MakeExactPropagator(model);
      const State rest{};
      PhaseState start{rest, InitialRegion(model, rest, model.phase_rad)};
      for (int n = 0; n < kTransient; ++n) {
        ASSERT_EQ(lead->Advance(n, 0.0, model.Period(), &start, nullptr, nullptr),
                  RunOutcome::kCompleted);
      }
      PhaseState end[2] = {start, start};
      OrbitMetrics metrics[2];
      ScaledMatrix2 monodromy[2];
      std::int64_t evaluations[2] = {0, 0};
      for (int envelopes = 0; envelopes < 2; ++envelopes) {
        auto propagator = MakeExactPropagator(model);
        OrbitObserver observer(model, kWatched * model.Period(), 256 * kWatched,
                               {.keep_samples = false, .with_tangent = tangent,
                                .with_envelopes = envelopes == 1});
        for (int p = 0; p < kWatched; ++p) {
          ASSERT_EQ(
              propagator->Advance(p, 0.0, model.Period(), &end[envelopes], &observer, nullptr),
              RunOutcome::kCompleted);
        }
        metrics[envelopes] = observer.Finish();
        monodromy[envelopes] = observer.monodromy();
        evaluations[envelopes] = propagator->statistics().evaluations;
      }
      EXPECT_EQ(end[0].state.x_m, end[1].state.x_m);
      EXPECT_EQ(end[0].state.v_m_s, end[1].state.v_m_s);
      ExpectSameMetrics(metrics[0], metrics[1]);
      EXPECT_EQ(monodromy[0].log_scale, monodromy[1].log_scale);
      EXPECT_EQ(monodromy[0].m.a11, monodromy[1].m.a11);
      EXPECT_EQ(monodromy[0].m.a12, monodromy[1].m.a12);
      EXPECT_EQ(monodromy[0].m.a21, monodromy[1].m.a21);
      EXPECT_EQ(monodromy[0].m.a22, monodromy[1].m.a22);
      EXPECT_TRUE(metrics[0].x_envelope.empty());
      EXPECT_TRUE(metrics[0].a_envelope.empty());
      EXPECT_LE(evaluations[0], evaluations[1]);
    }
  }
}

// The option as a caller meets it: a steady state without envelopes is the one with
// them, envelopes aside, and costs the paper's impacting cases well under half the
// closed-form evaluations (measured 941-1,665 against 2,448-5,260 with them, for the
// whole steady state; cost_budget_test holds both).
TEST(EnvelopePruning, SteadyStateWithoutEnvelopesIsTheSameAndCheaper) {
  for (const DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    for (const double alpha : {0.5, 0.996, 2.0}) {
      SCOPED_TRACE(std::string(ToString(law)) + " alpha " + std::to_string(alpha));
      const Model model = testing::PaperModel(alpha, law);
      SteadyStateOptions options;
      options.keep_orbit_samples = true;
      const SteadyStateResult without = SolveSteadyState(model, options);
      options.compute_envelopes = true;
      const SteadyStateResult with = SolveSteadyState(model, options);
      ASSERT_TRUE(without.converged());
      ASSERT_TRUE(with.converged());
      EXPECT_EQ(without.periods_to_converge, with.periods_to_converge);
      EXPECT_EQ(without.poincare_points.back().x_m, with.poincare_points.back().x_m);
      EXPECT_EQ(without.poincare_points.back().v_m_s, with.poincare_points.back().v_m_s);
      ExpectSameMetrics(without.metrics, with.metrics);
      EXPECT_EQ(without.orbit.x_m, with.orbit.x_m);
      EXPECT_EQ(without.orbit.a_m_s2, with.orbit.a_m_s2);
      ASSERT_EQ(without.orbit_events.size(), with.orbit_events.size());
      for (std::size_t i = 0; i < with.orbit_events.size(); ++i) {
        EXPECT_EQ(without.orbit_events[i].t_s, with.orbit_events[i].t_s);
        EXPECT_EQ(without.orbit_events[i].v_m_s, with.orbit_events[i].v_m_s);
        EXPECT_EQ(without.orbit_events[i].side, with.orbit_events[i].side);
        EXPECT_EQ(without.orbit_events[i].transition, with.orbit_events[i].transition);
      }
      for (int i = 0; i < 2; ++i) {
        EXPECT_EQ(without.floquet.multipliers[i].re, with.floquet.multipliers[i].re);
        EXPECT_EQ(without.floquet.multipliers[i].im, with.floquet.multipliers[i].im);
      }
      EXPECT_TRUE(without.metrics.x_envelope.empty());
      EXPECT_FALSE(with.metrics.x_envelope.empty());
      const bool impacting = alpha < 1.0;
      if (impacting) {
        EXPECT_LT(2 * without.statistics.evaluations, with.statistics.evaluations);
      }
    }
  }
}

}  // namespace
}  // namespace gearrattle::core::internal
