// Continuation against brute force: the folds it locates bracket the jumps of up and
// down sweeps, its stable points are the orbits the stroboscopic iteration settles on,
// and its events sit where the multipliers say they do.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gearrattle/continuation.h"
#include "gearrattle/sweep.h"
#include "stroboscopic_map.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

std::vector<BranchPoint> Trace(DampingLaw law, double load_ratio, double from, double to,
                               int max_points, ContinuationSummary* summary) {
  ContinuationSpec spec;
  spec.damping_law = law;
  spec.loading.load_ratio = load_ratio;
  spec.parameter = SweepParameter::kFrequencyHz;
  spec.start = from;
  spec.stop = to;
  spec.max_points = max_points;
  spec.steady.samples_per_period = 64;
  std::vector<BranchPoint> points;
  *summary = Continue(spec, nullptr, [&](const BranchPoint& p) { points.push_back(p); });
  return points;
}

std::vector<double> FoldsOf(const std::vector<BranchPoint>& branch) {
  std::vector<double> folds;
  for (const BranchPoint& p : branch) {
    if (p.event == BranchEvent::kFold) folds.push_back(p.value);
  }
  return folds;
}

// The brute-force sweep: a steady state per frequency, each from its neighbour's.
std::vector<SweepPoint> SweepFrequency(double from, double to, double step,
                                       ContinuationDirection direction) {
  SweepSpec spec;
  spec.damping_law = DampingLaw::kLinear;
  spec.loading.load_ratio = 5.0;
  spec.inner.parameter = SweepParameter::kFrequencyHz;
  for (double f = from; f <= to + 1e-9; f += step) spec.inner.values.push_back(f);
  spec.continuation = direction;
  spec.steady.keep_orbit_samples = false;
  spec.steady.samples_per_period = 64;
  return RunSweep(spec).points;
}

// Where the sweep jumps: between the two neighbouring values whose x_max differ by more
// than 0.03 b (the jumps here are ~0.08 b in x_max; the smooth parts change by less than
// 0.005 b per 25 Hz step, even next to the folds).
std::vector<std::pair<double, double>> Jumps(const std::vector<SweepPoint>& points, double b) {
  std::vector<std::pair<double, double>> jumps;
  for (std::size_t i = 1; i < points.size(); ++i) {
    if (std::abs(points[i].result.metrics.x_max_m - points[i - 1].result.metrics.x_max_m) >
        0.03 * b) {
      jumps.emplace_back(points[i - 1].inner_value, points[i].inner_value);
    }
  }
  return jumps;
}

TEST(Continuation, FoldsOfTheGsldResonanceBracketTheJumpsOfUpAndDownSweeps) {
  ContinuationSummary summary;
  const std::vector<BranchPoint> branch =
      Trace(DampingLaw::kLinear, 5.0, 2000.0, 9000.0, 400, &summary);
  ASSERT_EQ(summary.end, BranchEnd::kLeftInterval) << summary.message;
  const std::vector<double> folds = FoldsOf(branch);
  ASSERT_EQ(folds.size(), 2u);
  // In branch order: up to the upper fold, back to the lower one, then on up.
  const double upper = folds[0], lower = folds[1];
  ASSERT_GT(upper, lower);

  const double b = testing::PaperModel(5.0, DampingLaw::kLinear).half_backlash_m;
  const auto up = Jumps(SweepFrequency(4000.0, 7000.0, 25.0, ContinuationDirection::kForward), b);
  const auto down = Jumps(SweepFrequency(4000.0, 7000.0, 25.0, ContinuationDirection::kBackward), b);
  ASSERT_EQ(up.size(), 1u);
  ASSERT_EQ(down.size(), 1u);
  // The up sweep stays on the lower-frequency branch until its fold, and the down sweep
  // on the upper one until its fold: each jump brackets its fold.
  EXPECT_LE(up[0].first, upper);
  EXPECT_GE(up[0].second, upper);
  EXPECT_LE(down[0].first, lower);
  EXPECT_GE(down[0].second, lower);
}

TEST(Continuation, FoldPointsHaveAMultiplierAtPlusOneAndTheMiddleBranchIsUnstable) {
  ContinuationSummary summary;
  const std::vector<BranchPoint> branch =
      Trace(DampingLaw::kLinear, 5.0, 2000.0, 9000.0, 400, &summary);
  bool between_folds = false;
  int unstable_between = 0, points_between = 0;
  for (const BranchPoint& p : branch) {
    const FloquetAnalysis& f = p.orbit.floquet;
    if (p.event == BranchEvent::kFold) {
      // Located by the Illinois method on the test function mu - 1 to ~1e-10 in lambda;
      // the multiplier is then within ~1e-6 of 1 (its derivative in lambda is large).
      EXPECT_NEAR(f.multipliers[0].re, 1.0, 1e-6) << p.value;
      EXPECT_EQ(f.multipliers[0].im, 0.0);
      between_folds = !between_folds;
      continue;
    }
    if (between_folds) {
      ++points_between;
      if (!f.stable) ++unstable_between;
      EXPECT_GT(f.multipliers[0].re, 1.0) << "a saddle at " << p.value << " Hz";
    } else {
      EXPECT_TRUE(f.stable) << p.value << " Hz";
    }
  }
  EXPECT_GT(points_between, 3);
  EXPECT_EQ(unstable_between, points_between);
}

// A stable branch point is an attractor: a steady state started near it (1e-3 b away)
// settles on the same orbit.
TEST(Continuation, StableBranchPointsAreTheSteadyStatesASweepSettlesOn) {
  ContinuationSummary summary;
  const std::vector<BranchPoint> branch =
      Trace(DampingLaw::kLinear, 5.0, 2000.0, 9000.0, 400, &summary);
  const double b = testing::PaperModel(5.0, DampingLaw::kLinear).half_backlash_m;
  SweepSpec spec;
  spec.damping_law = DampingLaw::kLinear;
  spec.loading.load_ratio = 5.0;
  spec.inner.parameter = SweepParameter::kFrequencyHz;
  spec.steady.keep_orbit_samples = false;
  spec.steady.samples_per_period = 64;
  int compared = 0;
  for (std::size_t i = 0; i < branch.size(); i += 7) {
    const BranchPoint& p = branch[i];
    if (!p.orbit.floquet.stable || p.event != BranchEvent::kNone) continue;
    const State z = p.orbit.poincare_points.back();
    spec.inner.values = {p.value};
    spec.steady.initial_state = {z.x_m + 1e-3 * b, z.v_m_s};
    const SweepSummary sweep = RunSweep(spec);
    ASSERT_EQ(sweep.points.size(), 1u);
    const SteadyStateResult& settled = sweep.points[0].result;
    ASSERT_TRUE(settled.converged()) << p.value;
    // The corrector converges to 1e-12 b and the steady state to 1e-17 m (2e-13 b):
    // agreement to 1e-10 b leaves a margin of a hundred.
    EXPECT_NEAR(settled.poincare_points.back().x_m, z.x_m, 1e-10 * b) << p.value << " Hz";
    EXPECT_NEAR(settled.metrics.x_max_m, p.orbit.metrics.x_max_m, 1e-10 * b) << p.value << " Hz";
    ++compared;
  }
  EXPECT_GT(compared, 5);
}

// GSND at alpha 0.5: the period-1 branch below 3100 Hz loses stability through -1 at
// about 3068 Hz, where the stable period-2 orbit found at 3000 Hz is born.
TEST(Continuation, LocatesThePeriodDoublingWhereTheSubharmonicIsBorn) {
  ContinuationSummary summary;
  const std::vector<BranchPoint> down =
      Trace(DampingLaw::kNonlinear, 0.5, 3100.0, 3000.0, 100, &summary);
  ASSERT_EQ(summary.end, BranchEnd::kLeftInterval) << summary.message;
  const BranchPoint* doubling = nullptr;
  for (const BranchPoint& p : down) {
    if (p.event == BranchEvent::kPeriodDoubling) doubling = &p;
  }
  ASSERT_NE(doubling, nullptr);
  EXPECT_EQ(doubling->orbit.multiplicity, 1);
  // As for folds: the test function mu + 1 located to ~1e-6.
  EXPECT_NEAR(doubling->orbit.floquet.multipliers[0].re, -1.0, 1e-6);
  EXPECT_GT(doubling->value, 3000.0);
  EXPECT_LT(doubling->value, 3100.0);

  // The branch traced from the period-2 attractor at 3000 Hz upwards merges into the
  // period-1 branch at the same frequency (its k = 2 multiplier reaches +1 there).
  const std::vector<BranchPoint> up =
      Trace(DampingLaw::kNonlinear, 0.5, 3000.0, 3100.0, 300, &summary);
  ASSERT_FALSE(up.empty());
  EXPECT_EQ(up.front().orbit.multiplicity, 2);
  const BranchPoint* merge = nullptr;
  for (const BranchPoint& p : up) {
    if (p.event == BranchEvent::kPeriodDoubling && merge == nullptr) merge = &p;
  }
  ASSERT_NE(merge, nullptr);
  // Both located to ~1e-10 relative in frequency; 1e-6 Hz is generous.
  EXPECT_NEAR(merge->value, doubling->value, 1e-6 * doubling->value);
  EXPECT_EQ(up.back().orbit.multiplicity, 1);
  EXPECT_EQ(summary.multiplicity, 1);
}

// The doubling at ~3068 Hz carries the start of the period-2 branch (branch switching
// along the null vector of M + I): below the doubling, where the stable subharmonic of
// 3000 Hz lives, and a period-2 orbit there: the exact map returns to it after two
// periods to 1e-9 b and b w_n (the corrector's 1e-11 of b, times the map's contraction,
// with room) and not after one (the switch puts its two points ~1e-2 b apart).
TEST(Continuation, ThePeriodDoublingCarriesAStartOfThePeriodTwoBranch) {
  ContinuationSummary summary;
  const std::vector<BranchPoint> down =
      Trace(DampingLaw::kNonlinear, 0.5, 3100.0, 3000.0, 100, &summary);
  const BranchPoint* doubling = nullptr;
  for (const BranchPoint& p : down) {
    if (p.event == BranchEvent::kPeriodDoubling) doubling = &p;
  }
  ASSERT_NE(doubling, nullptr);
  ASSERT_TRUE(doubling->doubled_branch_start.has_value());
  EXPECT_LT(doubling->doubled_branch_value, doubling->value);
  EXPECT_GT(doubling->doubled_branch_value, doubling->value - 1.0);  // within 1 Hz of it
  const Model model = testing::PaperModel(0.5, DampingLaw::kNonlinear, doubling->doubled_branch_value);
  internal::StroboscopicMap map(model, SolverOptions{});
  const State z = *doubling->doubled_branch_start;
  internal::StroboscopicMap::Image once, twice;
  ASSERT_EQ(map.Apply(z, 1, false, &once, nullptr), RunOutcome::kCompleted);
  ASSERT_EQ(map.Apply(z, 2, false, &twice, nullptr), RunOutcome::kCompleted);
  EXPECT_LT(map.Norm(map.Difference(twice.state, z)), 1e-9);
  EXPECT_GT(map.Norm(map.Difference(once.state, z)), 1e-3);
}

TEST(Continuation, GrazingEventsMarkAChangeInTheSequenceOfContacts) {
  ContinuationSummary summary;
  const std::vector<BranchPoint> branch =
      Trace(DampingLaw::kLinear, 5.0, 2000.0, 9000.0, 400, &summary);
  const double b = testing::PaperModel(5.0, DampingLaw::kLinear).half_backlash_m;
  int grazings = 0;
  for (std::size_t i = 0; i < branch.size(); ++i) {
    if (branch[i].event != BranchEvent::kGrazing) continue;
    ++grazings;
    ASSERT_GT(i, 0u);
    ASSERT_LT(i + 1, branch.size());
    // The status (non-impact / single-sided) differs on the two sides of the event.
    EXPECT_NE(branch[i - 1].orbit.metrics.status, branch[i + 1].orbit.metrics.status)
        << branch[i].value << " Hz";
    // Located by bisection to where a turning point touches the boundary: within the
    // grazing tolerance, and flagged so.
    EXPECT_LT(branch[i].orbit.metrics.grazing_margin_m, kGrazingTolerance * b);
    EXPECT_TRUE(branch[i].orbit.floquet.grazing);
  }
  EXPECT_EQ(grazings, 2);
}

TEST(Continuation, RejectsTheInitialStateAsAParameterAndNamesTheField) {
  ContinuationSpec spec;
  spec.parameter = SweepParameter::kInitialX;
  spec.start = 0.0;
  spec.stop = 1e-5;
  try {
    Continue(spec, nullptr, [](const BranchPoint&) {});
    FAIL() << "no error";
  } catch (const InvalidInputError& e) {
    ASSERT_FALSE(e.violations().empty());
    EXPECT_EQ(e.violations()[0].field, "continuation.parameter");
  }
}

}  // namespace
}  // namespace gearrattle::core
