// Bifurcation diagrams: the state carried from value to value, the attractors described
// by their strobe points, and hysteresis between the up and down passes.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

#include "gearrattle/bifurcation.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

BifurcationSpec FrequencyDiagram(DampingLaw law, double alpha, double from, double to,
                                 std::uint64_t steps, DiagramDirection direction) {
  BifurcationSpec spec;
  spec.sweep.damping_law = law;
  spec.sweep.loading.load_ratio = alpha;
  spec.sweep.inner = SweepAxis::Linear(SweepParameter::kFrequencyHz, from, to, steps);
  spec.direction = direction;
  spec.attractor.transient_periods = 300;
  spec.attractor.periods = 200;
  spec.attractor.strobe_points = 8;
  return spec;
}

std::vector<DiagramPoint> Trace(const BifurcationSpec& spec) {
  std::vector<DiagramPoint> points;
  const DiagramSummary summary =
      TraceBifurcationDiagram(spec, nullptr, [&](const DiagramPoint& p) { points.push_back(p); });
  EXPECT_FALSE(summary.cancelled);
  EXPECT_EQ(summary.points, points.size());
  return points;
}

// Distinct strobe x values, to a micrometre-scale resolution far above the
// convergence of the attractor (1e-12 m) and far below the spread of a cycle (~1e-6 m).
std::size_t DistinctStrobeValues(const DiagramPoint& p) {
  std::set<long long> bins;
  for (const State& s : p.attractor.strobe_points) bins.insert(std::llround(s.x_m / 1e-10));
  return bins.size();
}

// GSND alpha 0.5: the period-1 orbit doubles at about 3068 Hz (continuation locates it):
// the diagram shows one branch above and two below.
TEST(Bifurcation, ShowsThePeriodDoublingAsOneBranchSplittingInTwo) {
  const auto points = Trace(FrequencyDiagram(DampingLaw::kNonlinear, 0.5, 3000.0, 3100.0, 11,
                                             DiagramDirection::kUp));
  ASSERT_EQ(points.size(), 11u);
  for (const DiagramPoint& p : points) {
    ASSERT_TRUE(p.valid);
    ASSERT_EQ(p.attractor.strobe_points.size(), 8u);
    const int expected_k = p.value < 3068.0 ? 2 : 1;
    if (std::abs(p.value - 3068.4) < 15.0) continue;  // slow convergence next to it
    EXPECT_EQ(p.attractor.verdict, AttractorVerdict::kPeriodic) << p.value;
    EXPECT_EQ(p.attractor.multiplicity, expected_k) << p.value;
    EXPECT_EQ(DistinctStrobeValues(p), static_cast<std::size_t>(expected_k)) << p.value;
    EXPECT_EQ(p.direction, DiagramDirection::kUp);
  }
  EXPECT_EQ(points.front().value, 3000.0);
  EXPECT_EQ(points.back().value, 3100.0);
}

// GSLD alpha 5 between its folds (about 4989 and 5686 Hz): the up pass stays on the
// low-amplitude branch, the down pass on the high one; outside they agree.
TEST(Bifurcation, UpAndDownPassesShowTheHysteresisBetweenTheFolds) {
  const auto points = Trace(FrequencyDiagram(DampingLaw::kLinear, 5.0, 4800.0, 5900.0, 12,
                                             DiagramDirection::kBoth));
  ASSERT_EQ(points.size(), 24u);
  const double b = testing::PaperModel(5.0, DampingLaw::kLinear).half_backlash_m;
  for (std::size_t i = 0; i < 12; ++i) {
    const DiagramPoint& up = points[i];
    const DiagramPoint& down = points[23 - i];  // the same value, on the way back
    ASSERT_EQ(up.direction, DiagramDirection::kUp);
    ASSERT_EQ(down.direction, DiagramDirection::kDown);
    ASSERT_EQ(up.value, down.value);
    const double gap =
        std::abs(up.attractor.strobe_points.back().x_m - down.attractor.strobe_points.back().x_m);
    if (up.value > 4990.0 && up.value < 5685.0) {
      EXPECT_GT(gap, 0.01 * b) << up.value << " Hz: two attractors";
    } else {
      // One attractor, converged to ~1e-17 m after 500 periods (|mu| < 0.8).
      EXPECT_LT(gap, 1e-12 * b) << up.value << " Hz: one attractor";
    }
  }
}

TEST(Bifurcation, RejectsAnAxisOverTheInitialStateAndASecondAxis) {
  BifurcationSpec spec = FrequencyDiagram(DampingLaw::kNonlinear, 0.5, 1.0, 2.0, 3,
                                          DiagramDirection::kUp);
  spec.sweep.inner.parameter = SweepParameter::kInitialX;
  spec.sweep.outer = SweepAxis::List(SweepParameter::kLoadRatio, {0.5});
  try {
    TraceBifurcationDiagram(spec, nullptr, {});
    FAIL() << "no error";
  } catch (const InvalidInputError& e) {
    ASSERT_EQ(e.violations().size(), 2u);
    EXPECT_EQ(e.violations()[0].field, "outer");
    EXPECT_EQ(e.violations()[1].field, "axis.parameter");
  }
}

TEST(Bifurcation, StopsAtOnceWhenCancelled) {
  CancellationToken cancel;
  cancel.Cancel();
  const DiagramSummary summary = TraceBifurcationDiagram(
      FrequencyDiagram(DampingLaw::kNonlinear, 0.5, 3000.0, 3100.0, 11, DiagramDirection::kBoth),
      &cancel, [](const DiagramPoint&) { ADD_FAILURE() << "a point after cancellation"; });
  EXPECT_TRUE(summary.cancelled);
  EXPECT_EQ(summary.points, 0u);
}

}  // namespace
}  // namespace gearrattle::core
