// The sweep plan: axis checks (conflicting axes named both ways), the grid laid out once,
// the selection of points a sharded client asks for, and continuation walks that can be
// stopped and resumed with the same results.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <string>

#include "gearrattle/input_error.h"
#include "gearrattle/sweep.h"
#include "gearrattle/sweep_plan.h"
#include "gearrattle/system_sweep_plan.h"
#include "system_test_models.h"

namespace gearrattle::core {
namespace {

SweepSpec LoadRatioSweep(std::uint64_t steps) {
  SweepSpec spec;
  spec.inner = SweepAxis::Linear(SweepParameter::kLoadRatio, 0.3, 1.2, steps);
  spec.steady.keep_orbit_samples = false;
  spec.steady.samples_per_period = 16;
  return spec;
}

// The fields of every violation the plan throws for `spec` (none: it was accepted).
std::vector<std::string> RejectedFields(const SweepSpec& spec) {
  try {
    SweepPlan plan(spec);
  } catch (const InvalidInputError& error) {
    std::vector<std::string> fields;
    for (const FieldViolation& v : error.violations()) fields.push_back(v.field);
    return fields;
  }
  return {};
}

bool Contains(const std::vector<std::string>& fields, const std::string& field) {
  return std::find(fields.begin(), fields.end(), field) != fields.end();
}

TEST(SweepPlan, LinearRangeHitsBothEndsExactly) {
  const SweepPlan plan(LoadRatioSweep(1000));
  ASSERT_EQ(plan.inner_values().size(), 1000u);
  EXPECT_EQ(plan.inner_values().front(), 0.3);
  EXPECT_EQ(plan.inner_values().back(), 1.2);
  EXPECT_EQ(SweepPlan(LoadRatioSweep(1)).inner_values(), std::vector<double>{0.3});
}

// The issue that led to the plan: the server accepted this and labelled both inner points
// with load ratios they did not use (the outer force amplitude overrode them).
TEST(SweepPlan, AxesOverBothFormsOfTheAmplitudeAreRejectedNamingBoth) {
  SweepSpec spec;
  spec.inner = SweepAxis::List(SweepParameter::kLoadRatio, {0.5, 0.9});
  spec.outer = SweepAxis::List(SweepParameter::kForceAmplitude, {1000, 2000});
  const std::vector<std::string> fields = RejectedFields(spec);
  EXPECT_TRUE(Contains(fields, "inner.parameter"));
  EXPECT_TRUE(Contains(fields, "outer.parameter"));
  spec.outer = SweepAxis::List(SweepParameter::kLoadRatio, {0.5});
  EXPECT_TRUE(Contains(RejectedFields(spec), "outer.parameter"));
}

TEST(SweepPlan, TeethMustBeWholeNumbersInRangeAndListed) {
  SweepSpec spec;
  spec.inner = SweepAxis::List(SweepParameter::kPinionTeeth, {25, 25.5});
  EXPECT_TRUE(Contains(RejectedFields(spec), "inner.values[1]"));
  spec.inner = SweepAxis::List(SweepParameter::kGearTeeth, {46, 1e9});
  EXPECT_TRUE(Contains(RejectedFields(spec), "inner.values[1]"));
  spec.inner = SweepAxis::Linear(SweepParameter::kGearTeeth, 20, 40, 3);
  EXPECT_TRUE(Contains(RejectedFields(spec), "inner.range"));
}

TEST(SweepPlan, ParametersMustExistInTheLoadingForm) {
  SweepSpec spec;
  spec.loading.torques = TorqueLoading{10.0, 5.0, 0.0, 0.0};
  spec.inner = SweepAxis::List(SweepParameter::kMeanForce, {100});
  EXPECT_TRUE(Contains(RejectedFields(spec), "inner.parameter"));
  spec.inner = SweepAxis::List(SweepParameter::kDrivingTorqueAmplitude, {4, 6});
  EXPECT_TRUE(RejectedFields(spec).empty());
  spec.loading.torques.reset();
  EXPECT_TRUE(Contains(RejectedFields(spec), "inner.parameter"));
}

TEST(SweepPlan, ContinuationCannotVaryTheInitialStateAlongItsLine) {
  SweepSpec spec = LoadRatioSweep(3);
  spec.inner = SweepAxis::List(SweepParameter::kInitialX, {0.0, 1e-5});
  spec.continuation = ContinuationDirection::kForward;
  EXPECT_TRUE(Contains(RejectedFields(spec), "continuation"));
  spec.continuation = ContinuationDirection::kNone;
  EXPECT_TRUE(RejectedFields(spec).empty());
}

TEST(SweepPlan, ARangeWithValuesOrNoPointsIsRejected) {
  SweepSpec spec = LoadRatioSweep(0);
  EXPECT_TRUE(Contains(RejectedFields(spec), "inner.range.steps"));
  spec = LoadRatioSweep(3);
  spec.inner.values = {0.5};
  EXPECT_TRUE(Contains(RejectedFields(spec), "inner.values"));
  spec.inner = SweepAxis::List(SweepParameter::kLoadRatio, {});
  EXPECT_TRUE(Contains(RejectedFields(spec), "inner.values"));
}

// A service counts the grid before it builds anything: 10^8 x 10^8 points must not
// overflow into a small number that passes its limit.
TEST(SweepPlan, GridPointsAreCountedWithoutBuildingAndSaturate) {
  SweepSpec spec = LoadRatioSweep(100'000'000);
  EXPECT_EQ(CountGridPoints(spec), 100'000'000u);
  spec.outer = SweepAxis::Linear(SweepParameter::kDampingRatio, 0.01, 0.2,
                                 std::numeric_limits<std::uint64_t>::max() / 2);
  EXPECT_EQ(CountGridPoints(spec), std::numeric_limits<std::uint64_t>::max());
}

TEST(SweepPlan, SelectionPicksPointsAndKeepsTheirIndices) {
  SweepSpec spec = LoadRatioSweep(10);
  spec.points = {{2, 4}, {7, 8}};
  const SweepPlan plan(spec);
  EXPECT_EQ(plan.selected_size(), 3u);
  ASSERT_EQ(plan.work().size(), 3u);
  EXPECT_EQ(plan.work()[0].inner_begin, 2u);
  EXPECT_EQ(plan.work()[2].inner_begin, 7u);
  spec.points = {{4, 6}, {5, 7}};
  EXPECT_TRUE(Contains(RejectedFields(spec), "points[1]"));
  spec.points = {{8, 11}};
  EXPECT_TRUE(Contains(RejectedFields(spec), "points[0]"));
  // Under continuation a selection holds whole lines.
  spec.outer = SweepAxis::List(SweepParameter::kDampingRatio, {0.02, 0.05, 0.1});
  spec.continuation = ContinuationDirection::kForward;
  spec.points = {{10, 25}};
  EXPECT_TRUE(Contains(RejectedFields(spec), "points[0]"));
  spec.points = {{10, 30}};
  EXPECT_EQ(SweepPlan(spec).work().size(), 2u);
}

TEST(SweepPlan, SelectedPointsEqualTheSameIndicesOfTheWholeSweep) {
  SweepSpec spec = LoadRatioSweep(12);
  const SweepSummary whole = RunSweep(spec);
  spec.points = {{3, 5}, {10, 12}};
  const SweepSummary part = RunSweep(spec);
  ASSERT_EQ(part.points.size(), 4u);
  for (const SweepPoint& p : part.points) {
    const SweepPoint& q = whole.points[p.index];
    EXPECT_EQ(p.inner_value, q.inner_value);
    EXPECT_EQ(p.result.metrics.x_max_m, q.result.metrics.x_max_m) << p.index;
  }
}

// A walk stopped half way (a borrowed worker handing its line back) and resumed from the
// rest it returns gives the points of an uninterrupted walk, start states included.
TEST(SweepPlan, AWalkStoppedAndResumedGivesTheUninterruptedResults) {
  for (const ContinuationDirection direction :
       {ContinuationDirection::kForward, ContinuationDirection::kBackward}) {
    SweepSpec spec = LoadRatioSweep(6);
    spec.continuation = direction;
    const SweepPlan plan(spec);
    ASSERT_EQ(plan.work().size(), 1u);
    std::vector<std::pair<std::size_t, State>> straight, resumed;
    auto solver = [](std::vector<std::pair<std::size_t, State>>* log) {
      return [log](const SweepPointInputs& p) -> std::optional<State> {
        log->emplace_back(p.inner_index, p.steady.initial_state);
        return SolveSweepPoint(p, nullptr).result.poincare_points.back();
      };
    };
    EXPECT_FALSE(plan.Walk(plan.work()[0], solver(&straight), [] { return true; }).has_value());
    int allowed = 2;
    const auto rest = plan.Walk(plan.work()[0], solver(&resumed), [&] { return allowed-- > 0; });
    ASSERT_TRUE(rest.has_value());
    EXPECT_FALSE(plan.Walk(*rest, solver(&resumed), [] { return true; }).has_value());
    ASSERT_EQ(resumed.size(), straight.size());
    for (std::size_t i = 0; i < straight.size(); ++i) {
      EXPECT_EQ(resumed[i].first, straight[i].first);
      EXPECT_EQ(resumed[i].second.x_m, straight[i].second.x_m) << i;
      EXPECT_EQ(resumed[i].second.v_m_s, straight[i].second.v_m_s) << i;
    }
  }
}

TEST(SweepPlan, AnOuterAxisOverTheInitialStateStartsEachLineThere) {
  SweepSpec spec = LoadRatioSweep(2);
  spec.outer = SweepAxis::List(SweepParameter::kInitialX, {0.0, 2e-5});
  spec.continuation = ContinuationDirection::kForward;
  const SweepPlan plan(spec);
  ASSERT_EQ(plan.work().size(), 2u);
  EXPECT_EQ(plan.work()[1].start.x_m, 2e-5);
  // Along the line the start comes from continuation, not from the outer value.
  const SweepPointInputs second = plan.Point(1, 1, State{3e-5, 0.1});
  EXPECT_EQ(second.steady.initial_state.x_m, 3e-5);
}

}  // namespace
}  // namespace gearrattle::core

namespace gearrattle::core {
namespace {

// NaN at every point is a malformed request; NaN in the base of the field an axis sets
// is replaced at every point and harms nothing.
TEST(SweepPlan, AnInputNonFiniteAtEveryPointRejectsTheRequestWhole) {
  SweepSpec spec = LoadRatioSweep(3);
  spec.gear_pair.damping_ratio = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(Contains(RejectedFields(spec), "model.gear_pair.damping_ratio"));
  spec.outer = SweepAxis::List(SweepParameter::kDampingRatio, {0.02, 0.05});
  EXPECT_TRUE(RejectedFields(spec).empty());
  // A finite value the model rejects is the points' business: each is reported.
  spec = LoadRatioSweep(3);
  spec.loading.frequency_hz = 0.0;
  EXPECT_TRUE(RejectedFields(spec).empty());
}

}  // namespace
}  // namespace gearrattle::core

namespace gearrattle::core {
namespace {

SystemSweepSpec FrequencyByStartSweep(ContinuationDirection continuation) {
  SystemSweepSpec spec;
  spec.system = Nlvib(0.7);
  spec.inner = SystemParameter::FrequencyHz();
  spec.inner_values = {0.10, 0.11, 0.12, 0.13};
  spec.outer = ParseSystemParameter("initial_state.q[q1]", spec.system, "outer");
  spec.outer_values = {-0.5, 0.0, 0.5};
  spec.continuation = continuation;
  return spec;
}

// A system's plan lays out its work as the gear pair's does (LayOutSweepWork): a point
// per item without continuation, a line per item under it, a selection's indices kept.
TEST(SystemSweepPlan, LaysOutItsWorkAsTheGearPairsPlan) {
  SystemSweepSpec spec = FrequencyByStartSweep(ContinuationDirection::kNone);
  spec.points = {{1, 3}, {9, 12}};
  const SystemSweepPlan points(spec);
  ASSERT_EQ(points.work().size(), 5u);
  EXPECT_EQ(points.selected_size(), 5u);
  EXPECT_EQ(points.work()[2].outer_index, 2u);  // index 9 = outer 2, inner 1
  EXPECT_EQ(points.work()[2].inner_begin, 1u);
  EXPECT_EQ(points.work()[2].inner_end, 2u);
  EXPECT_EQ(points.work()[2].start.q, (std::vector<double>{0.5, 0.0}));  // the outer start
  spec = FrequencyByStartSweep(ContinuationDirection::kForward);
  spec.points = {{4, 12}};
  const SystemSweepPlan lines(spec);
  ASSERT_EQ(lines.work().size(), 2u);
  EXPECT_EQ(lines.work()[0].outer_index, 1u);
  EXPECT_EQ(lines.work()[0].inner_end, 4u);
  // Part of a line under continuation is refused, naming the range.
  spec.points = {{4, 6}};
  try {
    const SystemSweepPlan refused(spec);
    ADD_FAILURE() << "a part of a line was accepted";
  } catch (const InvalidInputError& error) {
    EXPECT_EQ(error.violations().front().field, "points[0]");
  }
}

// As the gear pair's: a line stopped part-way and resumed from the rest the walk returns
// gives every point the start it would have had, each from its neighbour's result (here
// a stand-in: the point's frequency as q1), the line's first from the outer axis's start.
TEST(SystemSweepPlan, AWalkStoppedAndResumedGivesTheUninterruptedStarts) {
  for (const ContinuationDirection direction :
       {ContinuationDirection::kForward, ContinuationDirection::kBackward}) {
    const SystemSweepPlan plan(FrequencyByStartSweep(direction));
    const SystemSweepPlan::WorkItem& line = plan.work()[2];
    std::vector<std::pair<std::size_t, std::vector<double>>> straight, resumed;
    auto solver = [](std::vector<std::pair<std::size_t, std::vector<double>>>* log) {
      return [log](const SystemSweepPointInputs& p) -> std::optional<SystemStart> {
        log->emplace_back(p.inner_index, p.steady.initial_q);
        EXPECT_EQ(p.system.forcing.frequency_hz, p.inner_value);
        return SystemStart{{p.inner_value, 0.0}, {0.0, 0.0}};
      };
    };
    EXPECT_FALSE(plan.Walk(line, solver(&straight), [] { return true; }).has_value());
    int allowed = 2;
    const auto rest = plan.Walk(line, solver(&resumed), [&] { return allowed-- > 0; });
    ASSERT_TRUE(rest.has_value());
    EXPECT_FALSE(plan.Walk(*rest, solver(&resumed), [] { return true; }).has_value());
    ASSERT_EQ(straight.size(), 4u);
    EXPECT_EQ(resumed, straight);
    EXPECT_EQ(straight.front().second, (std::vector<double>{0.5, 0.0}));
    const std::size_t second = direction == ContinuationDirection::kForward ? 1 : 2;
    EXPECT_EQ(straight[1].first, second);
    EXPECT_EQ(straight[1].second[0], plan.spec().inner_values[straight[0].first]);
  }
}

}  // namespace
}  // namespace gearrattle::core
