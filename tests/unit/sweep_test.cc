// Parameter sweeps: grids, determinism across thread counts, continuation, bad points,
// cancellation.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <set>

#include "gearrattle/input_error.h"
#include "gearrattle/sweep.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

SweepSpec AlphaSweep(int points, int threads) {
  SweepSpec spec;
  spec.inner = SweepAxis::Linear(SweepParameter::kLoadRatio, 0.3, 1.2, points);
  spec.steady.keep_orbit_samples = false;
  spec.steady.samples_per_period = 16;
  spec.threads = threads;
  return spec;
}

bool BitwiseEqual(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(Sweep, ResultsAreBitwiseIdenticalForAnyThreadCount) {
  const SweepSummary one = RunSweep(AlphaSweep(40, 1));
  const SweepSummary two = RunSweep(AlphaSweep(40, 2));
  const SweepSummary five = RunSweep(AlphaSweep(40, 5));
  ASSERT_EQ(one.points.size(), 40u);
  for (const SweepSummary* other : {&two, &five}) {
    ASSERT_EQ(other->points.size(), one.points.size());
    for (std::size_t i = 0; i < one.points.size(); ++i) {
      const SteadyStateResult& a = one.points[i].result;
      const SteadyStateResult& b = other->points[i].result;
      EXPECT_EQ(a.periods_to_converge, b.periods_to_converge);
      EXPECT_EQ(a.metrics.status, b.metrics.status);
      EXPECT_TRUE(BitwiseEqual(a.metrics.x_max_m, b.metrics.x_max_m)) << i;
      EXPECT_TRUE(BitwiseEqual(a.metrics.a_min_m_s2, b.metrics.a_min_m_s2)) << i;
      EXPECT_TRUE(BitwiseEqual(a.poincare_points.back().v_m_s, b.poincare_points.back().v_m_s));
    }
  }
}

// Over alpha the statuses follow the paper's fig. 11 (at 20 Hz): double-sided below
// ~0.9939, single-sided up to H(r) ~ 1 + 1e-5, non-impact above.
TEST(Sweep, AlphaSweepVisitsTheStatusesInThePapersOrder) {
  const SweepSummary summary = RunSweep(AlphaSweep(91, 2));
  int stage = 0;
  for (const SweepPoint& p : summary.points) {
    const ImpactStatus status = p.result.metrics.status;
    const int this_stage = status == ImpactStatus::kDoubleSided          ? 0
                           : status == ImpactStatus::kSingleSidedDriving ? 1
                                                                         : 2;
    EXPECT_GE(this_stage, stage) << "alpha " << p.inner_value;
    stage = std::max(stage, this_stage);
    if (p.inner_value < 0.99) {
      EXPECT_EQ(status, ImpactStatus::kDoubleSided) << p.inner_value;
    }
    if (p.inner_value > 1.001) {
      EXPECT_EQ(status, ImpactStatus::kNonImpact) << p.inner_value;
    }
  }
  EXPECT_EQ(stage, 2);
}

TEST(Sweep, TwoDimensionalGridIndexesInnerFastest) {
  SweepSpec spec = AlphaSweep(3, 2);
  spec.outer = SweepAxis::List(SweepParameter::kDampingRatio, {0.02, 0.1});
  std::atomic<int> callbacks{0};
  std::set<std::size_t> seen;
  const SweepSummary summary = RunSweep(spec, nullptr, [&](const SweepPoint& p) {
    ++callbacks;
    seen.insert(p.index);  // calls are serialized by the sweep
  });
  ASSERT_EQ(summary.points.size(), 6u);
  EXPECT_EQ(callbacks.load(), 6);
  EXPECT_EQ(seen.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    const SweepPoint& p = summary.points[i];
    EXPECT_EQ(p.index, i);
    EXPECT_EQ(p.inner_index, i % 3);
    EXPECT_EQ(p.outer_index, i / 3);
    EXPECT_EQ(p.inner_value, SweepPlan(spec).inner_values()[i % 3]);
    EXPECT_EQ(p.outer_value, spec.outer->values[i / 3]);
  }
  // More damping, smaller rattle (paper, fig. 14).
  EXPECT_GT(summary.points[0].result.metrics.x_max_m - summary.points[0].result.metrics.x_min_m,
            summary.points[3].result.metrics.x_max_m - summary.points[3].result.metrics.x_min_m);
}


// A point with a rejected input is reported as such; the others still run.
TEST(Sweep, ReportsInvalidPointsWithoutStoppingTheRest) {
  SweepSpec spec;
  spec.inner = SweepAxis::List(SweepParameter::kDampingRatio, {0.05, 1.0, 0.1});
  spec.steady.keep_orbit_samples = false;
  const SweepSummary summary = RunSweep(spec);
  ASSERT_EQ(summary.points.size(), 3u);
  EXPECT_TRUE(summary.points[0].valid);
  EXPECT_FALSE(summary.points[1].valid);
  ASSERT_EQ(summary.points[1].violations.size(), 1u);
  EXPECT_EQ(summary.points[1].violations[0].field, "model.gear_pair.damping_ratio");
  EXPECT_TRUE(summary.points[2].valid);
  EXPECT_TRUE(summary.points[2].result.converged());
}

// Continuation: each point starts from its neighbour's strobe point. Where the attractor
// is unique the answer is the same as from rest; the start states differ.
TEST(Sweep, ContinuationStartsEachPointFromItsNeighbour) {
  SweepSpec spec = AlphaSweep(5, 1);
  const SweepSummary cold = RunSweep(spec);
  spec.continuation = ContinuationDirection::kForward;
  const SweepSummary forward = RunSweep(spec);
  spec.continuation = ContinuationDirection::kBackward;
  const SweepSummary backward = RunSweep(spec);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(cold.points[i].result.metrics.status, forward.points[i].result.metrics.status);
    EXPECT_EQ(cold.points[i].result.metrics.status, backward.points[i].result.metrics.status);
    // The same attractor: strobe points agree to the convergence tolerance (1e-17 m),
    // with margin for the last bits a floating-point fixed point may cycle through.
    EXPECT_NEAR(cold.points[i].result.poincare_points.back().x_m,
                forward.points[i].result.poincare_points.back().x_m, 1e-15);
  }
  // Started near the answer, continuation needs no more periods than a cold start.
  EXPECT_LE(forward.points[4].result.periods_to_converge, cold.points[4].result.periods_to_converge);
}

TEST(Sweep, StopsWhenCancelled) {
  CancellationToken token;
  token.Cancel();
  const SweepSummary summary = RunSweep(AlphaSweep(100, 2), &token);
  EXPECT_TRUE(summary.cancelled);
}

TEST(Sweep, ParameterNamesRoundTrip) {
  for (const char* name : {"load_ratio", "mean_force_n", "frequency_hz", "mesh_stiffness_n_per_m",
                           "damping_ratio", "half_backlash_m", "module_mm", "phase_rad",
                           "pinion_teeth"}) {
    const auto parameter = SweepParameterFromString(name);
    ASSERT_TRUE(parameter.has_value()) << name;
    EXPECT_EQ(ToString(*parameter), name);
  }
  EXPECT_FALSE(SweepParameterFromString("alpha").has_value());
}

}  // namespace
}  // namespace gearrattle::core
