// What the paper reports (docs/model.md, "What the paper reports"), with our defaults.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "gearrattle/steady_state.h"
#include "gearrattle/sweep.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

std::vector<SweepPoint> Sweep(SweepParameter parameter, double from, double to, int steps,
                              DampingLaw law) {
  SweepSpec spec;
  spec.damping_law = law;
  spec.inner = SweepAxis::Linear(parameter, from, to, steps);
  spec.steady.keep_orbit_samples = false;
  spec.steady.samples_per_period = 16;
  spec.threads = 2;
  return RunSweep(spec).points;
}

using Metric = std::function<double(const OrbitMetrics&)>;

// True when the metric moves strictly in one direction along the sweep.
bool Monotone(const std::vector<SweepPoint>& points, const Metric& metric, bool increasing) {
  for (std::size_t i = 1; i < points.size(); ++i) {
    const double before = metric(points[i - 1].result.metrics);
    const double now = metric(points[i].result.metrics);
    if (increasing ? !(now > before) : !(now < before)) return false;
  }
  return true;
}

const Metric kXMax = [](const OrbitMetrics& m) { return m.x_max_m; };
const Metric kXMinMagnitude = [](const OrbitMetrics& m) { return -m.x_min_m; };
const Metric kAMax = [](const OrbitMetrics& m) { return m.a_max_m_s2; };
const Metric kAMinMagnitude = [](const OrbitMetrics& m) { return -m.a_min_m_s2; };

ImpactStatus StatusAt(double alpha) {
  SteadyStateOptions options;
  options.keep_orbit_samples = false;
  options.samples_per_period = 16;
  return SolveSteadyState(testing::PaperModel(alpha, DampingLaw::kNonlinear), options)
      .metrics.status;
}

// Paper, fig. 11 and conclusion 2: double-sided impacts for alpha < 0.9938 (GSND).
TEST(PaperReproduction, DoubleSidedThresholdIsThePapers09938) {
  double lo = 0.98, hi = 1.0;  // double-sided at lo, not at hi
  ASSERT_EQ(StatusAt(lo), ImpactStatus::kDoubleSided);
  ASSERT_NE(StatusAt(hi), ImpactStatus::kDoubleSided);
  while (hi - lo > 1e-7) {
    const double mid = 0.5 * (lo + hi);
    (StatusAt(mid) == ImpactStatus::kDoubleSided ? lo : hi) = mid;
  }
  // The paper gives four digits; our 20 Hz default was chosen to land on them
  // (docs/model.md): 0.99387.
  EXPECT_NEAR(lo, 0.9938, 1e-4);
}

// Fig. 11: max and min of DTE and acceleration in the impact region fall as alpha rises.
TEST(PaperReproduction, ExtremesFallAsTheLoadRatioRises) {
  for (DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    const auto points = Sweep(SweepParameter::kLoadRatio, 0.3, 0.95, 14, law);
    EXPECT_TRUE(Monotone(points, kXMax, false));
    EXPECT_TRUE(Monotone(points, kXMinMagnitude, false));
    EXPECT_TRUE(Monotone(points, kAMax, false));
  }
}

// Fig. 12: they grow with the load value F_m (alpha fixed at 0.5).
TEST(PaperReproduction, ExtremesGrowWithTheMeanForce) {
  for (DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    const auto points = Sweep(SweepParameter::kMeanForce, 200.0, 2000.0, 10, law);
    EXPECT_TRUE(Monotone(points, kXMax, true));
    EXPECT_TRUE(Monotone(points, kXMinMagnitude, true));
    EXPECT_TRUE(Monotone(points, kAMax, true));
    EXPECT_TRUE(Monotone(points, kAMinMagnitude, true));
  }
}

// Fig. 13: the DTE extremes fall as k_m rises. (The acceleration extremes rise with k_m
// in our results, unlike the paper's figure; docs/validation.md discusses it.)
TEST(PaperReproduction, DteExtremesFallAsMeshStiffnessRises) {
  for (DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    const auto points = Sweep(SweepParameter::kMeshStiffness, 5e7, 5e8, 10, law);
    EXPECT_TRUE(Monotone(points, kXMax, false));
    EXPECT_TRUE(Monotone(points, kXMinMagnitude, false));
  }
}

// Fig. 14: the acceleration extremes fall, about linearly, as zeta rises.
TEST(PaperReproduction, AccelerationExtremesFallAsDampingRises) {
  for (DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    const auto points = Sweep(SweepParameter::kDampingRatio, 0.02, 0.2, 10, law);
    EXPECT_TRUE(Monotone(points, kAMax, false));
    EXPECT_TRUE(Monotone(points, kAMinMagnitude, false));
    EXPECT_TRUE(Monotone(points, kXMinMagnitude, false));
  }
}

}  // namespace
}  // namespace gearrattle::core
