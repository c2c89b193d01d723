// The fixed-step sample grid: both ends of [0, t_end] are samples even when the decimal
// inputs are not exact in binary, and CountSamples says what Simulate delivers.
#include "gearrattle/sample_grid.h"

#include <gtest/gtest.h>

#include <vector>

#include "gearrattle/simulate.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

TEST(SampleGrid, KeepsTheEndWhenTheStepCountRoundsAbove) {
  // 3000 * 1e-5 evaluates to 0.030000000000000002 > 0.03: the end must still be a sample,
  // reported as t_end itself.
  ASSERT_GT(3000.0 * 1e-5, 0.03);
  const SampleGrid grid(0.03, 1e-5);
  EXPECT_EQ(grid.size(), 3001u);
  EXPECT_EQ(grid.Time(3000), 0.03);
  EXPECT_EQ(grid.Time(0), 0.0);
  EXPECT_EQ(grid.Time(1500), 1500.0 * 1e-5);
}

TEST(SampleGrid, ReportsAnEndJustBelowTEndAsTEnd) {
  // 3 * 0.1 = 0.30000000000000004: with t_end one ulp above 0.3 the rounding falls the
  // other way round for 0.3 itself; both spellings end on t_end.
  EXPECT_EQ(SampleGrid(0.3, 0.1).Time(3), 0.3);
  EXPECT_EQ(SampleGrid(0.30000000000000004, 0.1).Time(3), 0.30000000000000004);
  EXPECT_EQ(SampleGrid(0.3, 0.1).size(), 4u);
}

TEST(SampleGrid, EndsBeforeTEndWhenTheStepDoesNotDivideIt) {
  const SampleGrid grid(0.1, 3e-3);
  EXPECT_EQ(grid.size(), 34u);  // 0, 3e-3, ..., 33 * 3e-3 = 0.099
  EXPECT_EQ(grid.Time(33), 33.0 * 3e-3);
  EXPECT_FALSE(grid.Contains(0.1));
}

TEST(SampleGrid, ContainsExactlyItsTimes) {
  const SampleGrid grid(0.05, 1e-3);
  EXPECT_TRUE(grid.Contains(0.0));
  EXPECT_TRUE(grid.Contains(20.0 * 1e-3));
  EXPECT_TRUE(grid.Contains(0.05));
  EXPECT_FALSE(grid.Contains(0.0105));
  EXPECT_FALSE(grid.Contains(0.06));
}

TEST(SampleGrid, IsEmptyWithoutAStepAndSaturatesBeyondExactCounts) {
  EXPECT_TRUE(SampleGrid(0.05, 0.0).empty());
  EXPECT_EQ(SampleGrid(1e3, 1e-13).size(), SampleGrid::kSaturated);
}

TEST(CountSamples, MatchesWhatSimulateDelivers) {
  const Model model = testing::PaperModel(0.5, DampingLaw::kNonlinear);
  struct Case {
    double t_end, dt;
    std::vector<double> times;
  };
  const std::vector<Case> cases = {
      {0.1, 1e-3, {}},                          // dt divides t_end up to rounding
      {0.1, 3e-3, {}},                          // it does not
      {0.03, 1e-5, {}},                         // k dt rounds above t_end at the end
      {0.05, 0.0, {0.0, 0.01, 0.01, 0.05}},     // listed only, with a repeat
      {0.05, 1e-3, {0.0, 0.0105, 0.02, 0.05}},  // some on the grid, some off
      {0.3, 0.1, {0.3}},                        // the end listed and on the grid
  };
  for (const Case& c : cases) {
    SimulationOptions options;
    options.t_end_s = c.t_end;
    options.sample_dt_s = c.dt;
    options.sample_times_s = c.times;
    CollectingSink sink;
    const SimulationSummary summary = Simulate(model, options, &sink);
    ASSERT_EQ(summary.outcome, RunOutcome::kCompleted);
    EXPECT_EQ(CountSamples(options), static_cast<std::uint64_t>(summary.samples_written))
        << "t_end " << c.t_end << " dt " << c.dt;
    ASSERT_FALSE(sink.samples.empty());
    if (c.dt > 0.0 && SampleGrid(c.t_end, c.dt).Contains(c.t_end)) {
      EXPECT_EQ(sink.samples.t_s.back(), c.t_end) << "the last sample is t_end itself";
    }
  }
}

}  // namespace
}  // namespace gearrattle::core
