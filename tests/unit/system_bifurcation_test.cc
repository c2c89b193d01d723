// Bifurcation diagrams of systems: a gear pair written as a system draws the gear pair's
// own diagram (its hysteresis between the folds and its period doubling, value by value,
// with the state carried along both passes); a value where the system is invalid is
// reported and the pass goes on; bad axes are named.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "gearrattle/bifurcation.h"
#include "gearrattle/system_bifurcation.h"
#include "system_test_models.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

struct Case {
  DampingLaw law;
  double alpha, from, to;
  std::uint64_t steps;
  DiagramDirection direction;
};

// The gear pair's diagram and the system's, point by point. 1e-9 b on the last strobe
// state: both are exact and carry the same states, so they sit on the same attractors;
// after 300 + 200 periods both have converged far below that (|mu| < 0.9 away from the
// folds and the doubling), and their own rounding differs at ~1e-13 b.
TEST(SystemBifurcation, AGearPairAsASystemDrawsTheGearPairsDiagram) {
  for (const Case& c : {Case{DampingLaw::kLinear, 5.0, 4800.0, 5900.0, 12, DiagramDirection::kBoth},
                        Case{DampingLaw::kNonlinear, 0.5, 3000.0, 3100.0, 6, DiagramDirection::kUp}}) {
    SCOPED_TRACE(std::string(ToString(c.law)) + " alpha " + std::to_string(c.alpha));
    BifurcationSpec pair;
    pair.sweep.damping_law = c.law;
    pair.sweep.loading.load_ratio = c.alpha;
    pair.sweep.inner = SweepAxis::Linear(SweepParameter::kFrequencyHz, c.from, c.to, c.steps);
    pair.direction = c.direction;
    pair.attractor.transient_periods = 300;
    pair.attractor.periods = 200;
    pair.attractor.strobe_points = 4;
    std::vector<DiagramPoint> expected;
    TraceBifurcationDiagram(pair, nullptr, [&](const DiagramPoint& p) { expected.push_back(p); });

    SystemBifurcationSpec spec;
    const Model model = testing::PaperModel(c.alpha, c.law);
    spec.system = GearPairAsSystem(model);
    spec.parameter = SystemParameter::FrequencyHz();
    spec.axis = pair.sweep.inner;
    spec.direction = c.direction;
    spec.attractor.transient_periods = 300;
    spec.attractor.periods = 200;
    spec.attractor.strobe_points = 4;
    std::vector<SystemDiagramPoint> points;
    const DiagramSummary summary = TraceSystemBifurcationDiagram(
        spec, nullptr, [&](const SystemDiagramPoint& p) { points.push_back(p); });
    EXPECT_EQ(summary.points, points.size());
    ASSERT_EQ(points.size(), expected.size());
    const double b = model.half_backlash_m;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const SystemDiagramPoint& s = points[i];
      const DiagramPoint& p = expected[i];
      ASSERT_TRUE(s.valid);
      EXPECT_EQ(s.value_index, p.value_index);
      EXPECT_EQ(s.direction, p.direction);
      EXPECT_EQ(s.value, p.value);
      EXPECT_EQ(s.attractor.verdict, p.attractor.verdict) << s.value << " Hz";
      EXPECT_EQ(s.attractor.multiplicity, p.attractor.multiplicity) << s.value << " Hz";
      ASSERT_EQ(s.attractor.strobe_states.size(), 4u);
      EXPECT_NEAR(s.attractor.strobe_states.back()[0], p.attractor.strobe_points.back().x_m, 1e-9 * b)
          << s.value << " Hz, " << ToString(s.direction);
      EXPECT_NEAR(s.attractor.exponents[0], p.attractor.exponents[0],
                  1e-6 * std::abs(p.attractor.exponents[0]) + 1e-9)
          << s.value << " Hz";
    }
  }
}

// NLvib's oscillator in the stop's stiffness, with a value where the system is invalid
// (a negative stiffness): that point says why, and the pass goes on from its start.
TEST(SystemBifurcation, AnInvalidValueIsReportedAndThePassGoesOn) {
  SystemBifurcationSpec spec;
  spec.system = Nlvib(0.66);
  spec.parameter = ParseSystemParameter("clearances[stop].stiffness", spec.system, "axis");
  spec.axis = SweepAxis::List(SweepParameter::kFrequencyHz, {100.0, -5.0, 50.0});
  spec.attractor.transient_periods = 1000;
  spec.attractor.periods = 200;
  std::vector<SystemDiagramPoint> points;
  TraceSystemBifurcationDiagram(spec, nullptr, [&](const SystemDiagramPoint& p) { points.push_back(p); });
  ASSERT_EQ(points.size(), 3u);
  EXPECT_TRUE(points[0].valid);
  EXPECT_FALSE(points[1].valid);
  EXPECT_EQ(points[1].violations.front().field, "system.clearances[0].stiffness");
  ASSERT_TRUE(points[2].valid);
  EXPECT_EQ(points[2].attractor.outcome, RunOutcome::kCompleted);
  EXPECT_EQ(points[2].attractor.exponents.size(), 4u);

  spec.axis = SweepAxis::List(SweepParameter::kFrequencyHz, {});
  spec.attractor.strobe_points = 500;
  spec.attractor.periods = 100;
  try {
    TraceSystemBifurcationDiagram(spec, nullptr, nullptr);
    FAIL() << "accepted";
  } catch (const InvalidInputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("axis.values"), std::string::npos) << what;
    EXPECT_NE(what.find("options.strobe_points"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace gearrattle::core
