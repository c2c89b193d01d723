// Time histories of coupled systems (SimulateSystem): a gear pair written as a system
// samples the gear pair's own Simulate; the exact engine's samples agree with CVODE's on
// an impacting two-DOF motion; the sampling rules are the gear pair's; the events
// alternate at the stops; bad options name their fields.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "gearrattle/model.h"
#include "gearrattle/simulate.h"
#include "gearrattle/system_simulate.h"
#include "system_test_models.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

class CollectingSystemSink final : public SystemTrajectorySink {
 public:
  void OnSamples(const SystemSampleBlock& block) override {
    ++blocks;
    largest_block = std::max(largest_block, block.size());
    samples.coordinates = block.coordinates;
    samples.clearances = block.clearances;
    samples.t_s.insert(samples.t_s.end(), block.t_s.begin(), block.t_s.end());
    samples.q.insert(samples.q.end(), block.q.begin(), block.q.end());
    samples.v.insert(samples.v.end(), block.v.begin(), block.v.end());
    samples.a.insert(samples.a.end(), block.a.begin(), block.a.end());
    samples.contact.insert(samples.contact.end(), block.contact.begin(), block.contact.end());
  }
  void OnClearanceEvent(const ClearanceEvent& event) override { events.push_back(event); }

  SystemSampleBlock samples;
  std::vector<ClearanceEvent> events;
  int blocks = 0;
  std::size_t largest_block = 0;
};

ClearanceContact ContactOf(std::int8_t region) {
  return region > 0 ? ClearanceContact::kUpper
                    : region < 0 ? ClearanceContact::kLower : ClearanceContact::kFree;
}

// Ten forcing periods of the paper's GSND and GSLD cases from rest, every sample and
// event of both engines. 1e-10 b and 1e-10 b w_n: two exact solutions of one motion whose
// switch times come from different searches (a few ulps each); rounding grows through
// the impacts of a transient from rest before the contraction wins, measured at ~1e-13.
TEST(SystemSimulate, AGearPairAsASystemSamplesTheGearPairsSimulation) {
  for (const DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    SCOPED_TRACE(std::string(ToString(law)));
    const Model model = testing::PaperModel(0.5, law);
    SimulationOptions pair_options;
    pair_options.t_end_s = 10.0 * model.Period();
    pair_options.sample_dt_s = model.Period() / 64.0;
    CollectingSink pair;
    ASSERT_EQ(Simulate(model, pair_options, &pair).outcome, RunOutcome::kCompleted);

    SystemSimulationOptions options;
    options.t_end_s = pair_options.t_end_s;
    options.sample_dt_s = pair_options.sample_dt_s;
    CollectingSystemSink system;
    const SystemSimulationSummary summary = SimulateSystem(GearPairAsSystem(model), options, &system);
    ASSERT_EQ(summary.outcome, RunOutcome::kCompleted) << summary.message;

    ASSERT_EQ(system.samples.size(), pair.samples.size());
    ASSERT_EQ(system.samples.coordinates, 1);
    ASSERT_EQ(system.samples.clearances, 1);
    const double b = model.half_backlash_m;
    const double wn = model.NaturalFrequency();
    double worst = 0.0;
    for (std::size_t i = 0; i < pair.samples.size(); ++i) {
      const Sample p = pair.samples.at(i);
      ASSERT_EQ(system.samples.t_s[i], p.t_s);
      EXPECT_NEAR(system.samples.q[i], p.x_m, 1e-10 * b) << "t = " << p.t_s;
      EXPECT_NEAR(system.samples.v[i], p.v_m_s, 1e-10 * b * wn) << "t = " << p.t_s;
      EXPECT_NEAR(system.samples.a[i], p.a_m_s2, 1e-10 * b * wn * wn) << "t = " << p.t_s;
      EXPECT_EQ(system.samples.contact[i], ContactOf(static_cast<std::int8_t>(p.region)))
          << "t = " << p.t_s;
      worst = std::max(worst, std::abs(system.samples.q[i] - p.x_m) / b);
    }
    ASSERT_EQ(system.events.size(), pair.events.size());
    for (std::size_t i = 0; i < pair.events.size(); ++i) {
      const ContactEvent& p = pair.events[i];
      const ClearanceEvent& s = system.events[i];
      EXPECT_NEAR(s.t_s, p.t_s, 1e-9 * model.Period());
      EXPECT_EQ(s.upper, p.side == ContactSide::kDriving);
      EXPECT_EQ(s.transition, p.transition);
      EXPECT_NEAR(s.gap_rate, p.v_m_s, 1e-9 * b * wn);
    }
    EXPECT_NEAR(summary.final_q[0], pair.samples.x_m.back(), 1e-10 * b);
    std::printf("[ measured ] %s: %zu samples, %zu events, worst |dq| %.1e b\n",
                std::string(ToString(law)).c_str(), pair.samples.size(), pair.events.size(), worst);
  }
}

// NLvib's two-DOF oscillator from rest over 20 periods at W = 0.65 rad/s (it hits the
// stop once a period after the transient): CVODE at rtol 1e-13 (atol 1e-17 m, i.e.
// 2e-13 of the stop distance) is the independent solution. 1e-8 of the stop distance:
// CVODE's global error over 20 periods with 16 impacts at those tolerances, measured at
// 8e-10 (7e-8 at rtol 1e-12; the exact samples also match scipy's DOP853 and Radau at
// rtol 1e-13 to 1e-14 at the first two period ends).
TEST(SystemSimulate, TheExactSamplesAgreeWithCvodesOnAnImpactingMotion) {
  const SystemModel system = Nlvib(0.65);
  SystemSimulationOptions options;
  options.t_end_s = 20.0 * system.Period();
  options.sample_dt_s = system.Period() / 50.0;
  CollectingSystemSink exact;
  ASSERT_EQ(SimulateSystem(system, options, &exact).outcome, RunOutcome::kCompleted);
  options.solver.kind = SolverKind::kCvode;
  options.solver.cvode.relative_tolerance = 1e-13;
  options.solver.cvode.absolute_tolerance_m = 1e-17;
  CollectingSystemSink cvode;
  ASSERT_EQ(SimulateSystem(system, options, &cvode).outcome, RunOutcome::kCompleted);

  ASSERT_EQ(exact.samples.size(), cvode.samples.size());
  ASSERT_GT(exact.events.size(), 10u) << "the motion must impact for this check to mean anything";
  ASSERT_EQ(exact.events.size(), cvode.events.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < exact.samples.q.size(); ++i) {
    EXPECT_NEAR(exact.samples.q[i], cvode.samples.q[i], 1e-8) << "entry " << i;
    EXPECT_NEAR(exact.samples.v[i], cvode.samples.v[i], 1e-8 * 10.0) << "entry " << i;  // rate ~10
    worst = std::max(worst, std::abs(exact.samples.q[i] - cvode.samples.q[i]));
  }
  for (std::size_t i = 0; i < exact.events.size(); ++i) {
    EXPECT_NEAR(exact.events[i].t_s, cvode.events[i].t_s, 1e-7) << "event " << i;
  }
  std::printf("[ measured ] exact vs CVODE: %zu samples, %zu events, worst |dq| %.1e\n",
              exact.samples.size(), exact.events.size(), worst);
}

// The gear pair's sampling rules: the grid with both ends, listed times merged once,
// blocks no larger than asked, the count CountSystemSamples predicts; between the events
// the stop's side is the one the samples show.
TEST(SystemSimulate, SamplesTheGridAndTheListedTimesAndAlternatesItsEvents) {
  const SystemModel system = Nlvib(0.65);
  SystemSimulationOptions options;
  options.t_end_s = 7.3 * system.Period();
  options.sample_dt_s = system.Period() / 10.0;
  options.sample_times_s = {0.0, 0.123, 0.123, options.t_end_s / 2.0, options.t_end_s};
  options.block_size = 7;
  CollectingSystemSink sink;
  const SystemSimulationSummary summary = SimulateSystem(system, options, &sink);
  ASSERT_EQ(summary.outcome, RunOutcome::kCompleted);
  EXPECT_EQ(static_cast<std::uint64_t>(summary.samples_written), CountSystemSamples(options));
  EXPECT_EQ(sink.samples.size(), static_cast<std::size_t>(summary.samples_written));
  EXPECT_EQ(sink.largest_block, 7u);
  EXPECT_EQ(sink.samples.t_s.front(), 0.0);
  EXPECT_EQ(sink.samples.t_s.back(), options.t_end_s);
  EXPECT_EQ(summary.t_reached_s, options.t_end_s);
  for (std::size_t i = 1; i < sink.samples.size(); ++i) {
    ASSERT_LT(sink.samples.t_s[i - 1], sink.samples.t_s[i]);
  }
  // The last sample is the final state.
  EXPECT_EQ(sink.samples.q[sink.samples.q.size() - 2], summary.final_q[0]);
  EXPECT_EQ(sink.samples.v.back(), summary.final_v[1]);

  ASSERT_FALSE(sink.events.empty());
  EXPECT_EQ(static_cast<std::size_t>(summary.events_written), sink.events.size());
  for (std::size_t i = 0; i < sink.events.size(); ++i) {
    const ClearanceEvent& e = sink.events[i];
    EXPECT_TRUE(e.upper);  // a unilateral stop: only the upper one exists
    EXPECT_EQ(e.transition, i % 2 == 0 ? ContactTransition::kEnter : ContactTransition::kLeave);
    EXPECT_EQ(e.gap_rate > 0.0, e.transition == ContactTransition::kEnter);
  }
  // A sample between the first entry and the next leave is in contact; q1 is past the stop.
  for (std::size_t i = 0; i < sink.samples.size(); ++i) {
    const double t = sink.samples.t_s[i];
    if (t > sink.events[0].t_s && t < sink.events[1].t_s) {
      EXPECT_EQ(sink.samples.contact[i], ClearanceContact::kUpper);
      EXPECT_GT(sink.samples.q[2 * i], 1.0);
    }
  }
  options.report_events = false;
  CollectingSystemSink quiet;
  EXPECT_EQ(SimulateSystem(system, options, &quiet).events_written, 0);
  EXPECT_TRUE(quiet.events.empty());
}

// A stop placed 1e-6 of the amplitude inside (or outside) the contact-free periodic
// motion of a two-DOF chain, for 12 phases of the forcing so that the motion's turning
// point falls anywhere in the scan's pieces: a graze that deep is found in every period,
// one that far away never. The scan's pieces are ~0.7 s here; between the ends of one a
// cubic misses the motion by up to ~2e-4 of its amplitude, so only the certified margin
// (not the interpolant alone) finds a 1e-6 graze wherever it falls.
TEST(SystemSimulate, AGrazeOfAMillionthOfTheAmplitudeIsFoundWhereverItFalls) {
  const double w = 0.7;  // rad/s, between the chain's two modes (0.62 and 1.62 rad/s)
  const int periods = 4;
  for (int k = 0; k < 12; ++k) {
    const double phase = 2.0 * M_PI * k / 12.0;
    SystemModel s;
    s.coordinates = {"q1", "q2"};
    s.mass = {{1.0, 0.0}, {0.0, 1.0}};
    s.stiffness = {{1.0, -1.0}, {-1.0, 2.0}};
    s.damping = {{0.03, -0.03}, {-0.03, 0.06}};
    s.forcing.frequency_hz = w / (2.0 * M_PI);
    s.forcing.harmonics = {{1, {0.0, 0.1}, {0.0, phase}}};
    // The periodic response q = Im(Q e^(i w t)), Q = (K - w^2 M + i w C)^-1 A e^(i phase).
    Eigen::Matrix2cd dynamic;
    dynamic << std::complex<double>(1.0 - w * w, 0.03 * w), std::complex<double>(-1.0, -0.03 * w),
        std::complex<double>(-1.0, -0.03 * w), std::complex<double>(2.0 - w * w, 0.06 * w);
    const Eigen::Vector2cd q_hat = dynamic.inverse() * Eigen::Vector2cd(0.0, 0.1 * std::exp(std::complex<double>(0.0, phase)));
    const double amplitude = std::abs(q_hat(0));
    SystemSimulationOptions options;
    options.t_end_s = periods * 2.0 * M_PI / w;
    options.initial_q = {q_hat(0).imag(), q_hat(1).imag()};
    options.initial_v = {w * q_hat(0).real(), w * q_hat(1).real()};
    for (const double depth : {1e-6, -1e-6}) {
      SCOPED_TRACE("phase " + std::to_string(phase) + ", depth " + std::to_string(depth));
      SystemModel stopped = s;
      stopped.clearances = {{"stop", {1.0, 0.0}, amplitude * (1.0 - depth), std::nullopt, 100.0, 0.0}};
      CollectingSystemSink sink;
      ASSERT_EQ(SimulateSystem(stopped, options, &sink).outcome, RunOutcome::kCompleted);
      const auto entries = std::count_if(sink.events.begin(), sink.events.end(), [](const ClearanceEvent& e) {
        return e.transition == ContactTransition::kEnter;
      });
      if (depth > 0.0) {
        // One entry per period at least (a graze may be one short contact or two).
        EXPECT_GE(entries, periods - 1);
      } else {
        EXPECT_EQ(entries, 0);
      }
    }
  }
}

// A motion that touches NLvib's stop to within rounding (a Newton iterate that continuation
// met next to its grazing at W = 0.5819 rad/s; q1 peaks at 1 - 4e-15): where phi and its
// slope both vanish to rounding, the scan used to halve a piece on both sides down to its
// depth limit (more than 10^7 evaluations for this one period: a hang, which ctest's
// timeout fails). The period takes 88 evaluations now; 2,000 leaves room for a finer scan
// and is far below what that failure costs. The end agrees with CVODE at rtol 1e-11 to
// 1e-7 (CVODE's own error over a period at that tolerance is ~1e-9).
TEST(SystemSimulate, ATouchWithinRoundingOfAStopCostsAFewEvaluations) {
  SystemModel s = Nlvib(0.8);
  s.forcing.frequency_hz = 0.092612203936490681;
  SystemSimulationOptions options;
  options.t_end_s = 1.0 / s.forcing.frequency_hz;
  options.initial_q = {0.98798329309536026, 0.65446030442925196};
  options.initial_v = {0.089938820396229982, 0.056096890698853714};
  CollectingSystemSink sink;
  const SystemSimulationSummary exact = SimulateSystem(s, options, &sink);
  ASSERT_EQ(exact.outcome, RunOutcome::kCompleted) << exact.message;
  EXPECT_LT(exact.statistics.evaluations, 2000);
  options.solver.kind = SolverKind::kCvode;
  options.solver.cvode.relative_tolerance = 1e-11;
  options.solver.cvode.absolute_tolerance_m = 1e-13;
  CollectingSystemSink cvode_sink;
  const SystemSimulationSummary cvode = SimulateSystem(s, options, &cvode_sink);
  ASSERT_EQ(cvode.outcome, RunOutcome::kCompleted) << cvode.message;
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(exact.final_q[i], cvode.final_q[i], 1e-7);
    EXPECT_NEAR(exact.final_v[i], cvode.final_v[i], 1e-7);
  }
}

TEST(SystemSimulate, BadOptionsNameTheirFields) {
  const SystemModel system = Nlvib(0.65);
  CollectingSystemSink sink;
  SystemSimulationOptions options;
  options.t_end_s = -1.0;
  options.initial_q = {0.0};
  options.sample_times_s = {0.5, 0.1};
  try {
    SimulateSystem(system, options, &sink);
    FAIL() << "accepted";
  } catch (const InvalidInputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("t_end_s"), std::string::npos) << what;
    EXPECT_NE(what.find("system.initial_state.q"), std::string::npos) << what;
    EXPECT_NE(what.find("sample_times_s[0]"), std::string::npos) << what;
  }
  options = SystemSimulationOptions{};
  options.t_end_s = 1e300;
  EXPECT_THROW(ValidateSystemSimulation(system, options), InvalidInputError);  // > 2^53 periods
  options.t_end_s = 1.0;
  EXPECT_THROW(SimulateSystem(system, options, nullptr), InvalidInputError);
}

}  // namespace
}  // namespace gearrattle::core
