// Continuation of systems: NLvib's two-DOF oscillator with a unilateral spring traced
// from W = 0.8 down to 0.5 rad/s, its grazing points against the closed-form linear
// response, its upper fold against NLvib's own harmonic balance and shooting (run once
// under Octave, tests/data/README.md), the stability along the branch against the
// stroboscopic map; and a gear pair written as a system against the gear-pair engine's
// folds.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <vector>

#include "gearrattle/continuation.h"
#include "gearrattle/system_continuation.h"
#include "gearrattle/system_simulate.h"
#include "gearrattle/system_steady_state.h"
#include "system_test_models.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;

std::vector<SystemBranchPoint> TraceNlvib(ContinuationSummary* summary) {
  SystemContinuationSpec spec;
  spec.system = Nlvib(0.8);
  spec.start = 0.8 / kTwoPi;
  spec.stop = 0.5 / kTwoPi;
  spec.max_points = 1000;
  std::vector<SystemBranchPoint> points;
  *summary = ContinueSystem(spec, nullptr, [&](const SystemBranchPoint& p) { points.push_back(p); });
  return points;
}

std::vector<double> EventsOf(const std::vector<SystemBranchPoint>& branch, BranchEvent event) {
  std::vector<double> w;
  for (const SystemBranchPoint& p : branch) {
    if (p.event == event) w.push_back(p.value * kTwoPi);
  }
  return w;
}

// The contact-free response q = Re(Q e^(i W t)) to 0.1 cos(W t) on q2:
// (K - W^2 M + i W C) Q = F.
Eigen::Vector2cd LinearResponse(double w) {
  Eigen::Matrix2cd a;
  const std::complex<double> iw(0.0, w);
  a << 1.0 - w * w + 0.03 * iw, -1.0 - 0.03 * iw, -1.0 - 0.03 * iw, 2.0 - w * w + 0.06 * iw;
  const Eigen::Vector2cd f(0.0, 0.1);
  return a.partialPivLu().solve(f);
}

// Its amplitude of q1, |Q1(W)|.
double LinearAmplitudeOfQ1(double w) { return std::abs(LinearResponse(w)(0)); }

// Where the contact-free q1 first reaches the stop at 1, searched by bisection in
// [low, high] (where the amplitude crosses 1 once).
double GrazingFrequency(double low, double high) {
  const bool rising = LinearAmplitudeOfQ1(low) < 1.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (low + high);
    ((LinearAmplitudeOfQ1(mid) < 1.0) == rising ? low : high) = mid;
  }
  return 0.5 * (low + high);
}

TEST(SystemContinuation, TracesNlvibsBranchWithItsFoldsDoublingsAndGrazings) {
  ContinuationSummary summary;
  const std::vector<SystemBranchPoint> branch = TraceNlvib(&summary);
  EXPECT_EQ(summary.end, BranchEnd::kLeftInterval) << summary.message;
  ASSERT_GT(branch.size(), 50u);

  // The grazings are where the contact-free response touches the stop: 0.653440 and
  // 0.581900 rad/s in closed form. 1e-7 rad/s: bisection to 2^-30 of a step of ~1e-3.
  const std::vector<double> grazings = EventsOf(branch, BranchEvent::kGrazing);
  ASSERT_EQ(grazings.size(), 2u);
  EXPECT_NEAR(grazings[0], GrazingFrequency(0.64, 0.66), 1e-7);
  EXPECT_NEAR(grazings[1], GrazingFrequency(0.57, 0.59), 1e-7);

  // The upper fold: NLvib's harmonic balance (21 harmonics) 0.755638 and its shooting
  // (Newmark, 4096 steps a period) 0.755628 rad/s; 2e-5 is twice their disagreement.
  const std::vector<double> folds = EventsOf(branch, BranchEvent::kFold);
  ASSERT_FALSE(folds.empty());
  const double upper_fold = *std::max_element(folds.begin(), folds.end());
  EXPECT_NEAR(upper_fold, 0.755628, 2e-5);
  EXPECT_NEAR(upper_fold, 0.755638, 2e-5);

  // Past the upper fold the orbit loses stability through period doubling and regains it
  // through another; further down a complex pair leaves and re-enters the unit circle.
  EXPECT_EQ(EventsOf(branch, BranchEvent::kPeriodDoubling).size(), 2u);
  EXPECT_EQ(EventsOf(branch, BranchEvent::kNeimarkSacker).size(), 2u);

  // The peak of the period-1 branch: NLvib's shooting says |Q_1| of q2 = 0.936310 at
  // W = 0.751161, its harmonic balance 0.937222 at 0.751553 (truncation and its solver's
  // tolerance). 1e-3 is their disagreement.
  double peak = 0.0;
  for (const SystemBranchPoint& p : branch) {
    peak = std::max(peak, p.orbit.coordinates[1].fourier_amplitudes[1]);
  }
  EXPECT_NEAR(peak, 0.936310, 1e-3);
  std::printf("[ measured ] %zu points, upper fold %.7f rad/s, grazings %.7f %.7f, peak %.6f\n",
              branch.size(), upper_fold, grazings[0], grazings[1], peak);
}

// Keeps nothing: only a run's final state is wanted.
class DiscardingSink final : public SystemTrajectorySink {
 public:
  void OnSamples(const SystemSampleBlock&) override {}
  void OnClearanceEvent(const ClearanceEvent&) override {}
};

// At each period doubling a period-2 orbit is found next to it by branch switching, and it
// is one: the system simulated from its start (plain propagation, no Newton) returns there
// after two periods (to 1e-9 of the stop distance: the corrector's 1e-10 in the scaled
// space, times the map's contraction) and not after one (the switch puts the doubled
// orbit's two points ~2e-2 of the scale apart).
TEST(SystemContinuation, EachPeriodDoublingComesWithAStartOfTheDoubledBranch) {
  ContinuationSummary summary;
  const std::vector<SystemBranchPoint> branch = TraceNlvib(&summary);
  int doublings = 0;
  for (const SystemBranchPoint& p : branch) {
    if (p.event != BranchEvent::kPeriodDoubling) continue;
    ++doublings;
    ASSERT_TRUE(p.doubled_branch_start.has_value()) << "W " << p.value * kTwoPi;
    const std::vector<double>& z = *p.doubled_branch_start;
    ASSERT_EQ(z.size(), 4u);
    // Next to the doubling: the doubled branch is a parabola in the parameter, 1e-2 along
    // its tangent is a small fraction of the branch's range (3e-2 of it, the switch's
    // reach, bounds it).
    EXPECT_LT(std::abs(p.doubled_branch_value - p.value), 3e-2 * std::abs(0.5 - 0.8) / kTwoPi);
    EXPECT_NE(p.doubled_branch_value, p.value);
    const SystemModel at = SystemAt(Nlvib(0.8), SystemParameter::FrequencyHz(), p.doubled_branch_value);
    auto after = [&](int periods) {
      SystemSimulationOptions options;
      options.initial_q = {z[0], z[1]};
      options.initial_v = {z[2], z[3]};
      options.t_end_s = periods * at.Period();
      options.sample_dt_s = options.t_end_s;
      DiscardingSink sink;
      const SystemSimulationSummary run = SimulateSystem(at, options, &sink);
      EXPECT_EQ(run.outcome, RunOutcome::kCompleted);
      std::vector<double> state = run.final_q;
      state.insert(state.end(), run.final_v.begin(), run.final_v.end());
      double distance = 0.0;
      for (std::size_t i = 0; i < 4; ++i) distance = std::max(distance, std::abs(state[i] - z[i]));
      return distance;
    };
    EXPECT_LT(after(2), 1e-9) << "W " << p.doubled_branch_value * kTwoPi;
    EXPECT_GT(after(1), 1e-2) << "W " << p.doubled_branch_value * kTwoPi;
  }
  EXPECT_EQ(doublings, 2);
}

// Where the branch says stable, the stroboscopic map from its state stays on it (the
// orbit attracts); where it says unstable, the map leaves it.
TEST(SystemContinuation, StabilityAlongTheBranchIsWhatTheMapDoes) {
  ContinuationSummary summary;
  const std::vector<SystemBranchPoint> branch = TraceNlvib(&summary);
  int checked_stable = 0, checked_unstable = 0;
  for (std::size_t i = 0; i < branch.size(); i += 7) {
    const SystemBranchPoint& p = branch[i];
    if (p.event != BranchEvent::kNone || p.orbit.floquet.grazing) continue;
    const double largest = std::exp(p.orbit.floquet.multipliers[0].log_modulus);
    if (std::abs(largest - 1.0) < 0.02) continue;  // too slow to tell in a few hundred periods
    SystemSteadyOptions options;
    const std::vector<double>& z = p.orbit.strobe_states.back();
    options.initial_q = {z[0], z[1]};
    options.initial_v = {z[2], z[3]};
    // A small push off the orbit, 1e-6 of the stop distance.
    options.initial_q[0] += 1e-6;
    options.max_periods = 3000;
    const SystemSteadyResult settled = SolveSystemSteadyState(SystemAt(Nlvib(0.8), SystemParameter::FrequencyHz(), p.value), options);
    const bool back = settled.converged() && settled.multiplicity == 1 &&
                      std::abs(settled.strobe_states.back()[0] - z[0]) < 1e-8;
    EXPECT_EQ(back, p.orbit.floquet.stable) << "W " << p.value * kTwoPi << ", |mu| " << largest;
    (p.orbit.floquet.stable ? checked_stable : checked_unstable) += 1;
  }
  EXPECT_GT(checked_stable, 5);
  EXPECT_GT(checked_unstable, 1);
}

// Shooting finds an unstable orbit of the branch from a guess next to it: the orbit the
// continuation traced, to the corrector's tolerance, with the same multipliers.
TEST(SystemShooting, FindsAnUnstableOrbitOfTheBranchFromANearbyGuess) {
  ContinuationSummary summary;
  const std::vector<SystemBranchPoint> branch = TraceNlvib(&summary);
  const SystemBranchPoint* unstable = nullptr;
  for (const SystemBranchPoint& p : branch) {
    if (p.event == BranchEvent::kNone && !p.orbit.floquet.stable && p.value * kTwoPi > 0.68 &&
        p.value * kTwoPi < 0.73) {
      unstable = &p;  // on the middle branch, between the folds
      break;
    }
  }
  ASSERT_NE(unstable, nullptr);
  const std::vector<double>& z = unstable->orbit.strobe_states.back();
  SystemShootingOptions options;
  options.guess_q = {z[0] + 1e-3, z[1] - 1e-3};  // 1e-3 of the stop distance off the orbit
  options.guess_v = {z[2], z[3]};
  const SystemSteadyResult orbit =
      FindSystemPeriodicOrbit(SystemAt(Nlvib(0.8), SystemParameter::FrequencyHz(), unstable->value), options);
  ASSERT_TRUE(orbit.converged()) << orbit.message;
  EXPECT_FALSE(orbit.floquet.stable);
  // Both are corrected to 1e-10 of the scaled residual; the orbit's sensitivity (its
  // largest |mu| is about 1.5 here) makes that a few 1e-10 in the state.
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(orbit.strobe_states.back()[i], z[i], 1e-8) << i;
  EXPECT_NEAR(orbit.floquet.multipliers[0].log_modulus,
              unstable->orbit.floquet.multipliers[0].log_modulus, 1e-6);
}

// The gear pair's GSLD resonance at alpha 5 (docs/dynamics.md): both engines find the
// two folds at the same frequencies. 1e-6 relative: each locates a fold to ~1e-7 of its
// step by its own search.
TEST(SystemContinuation, AGearPairAsASystemHasTheGearPairsFolds) {
  ContinuationSpec pair_spec;
  pair_spec.damping_law = DampingLaw::kLinear;
  pair_spec.loading.load_ratio = 5.0;
  pair_spec.parameter = SweepParameter::kFrequencyHz;
  pair_spec.start = 2000.0;
  pair_spec.stop = 9000.0;
  pair_spec.max_points = 400;
  pair_spec.steady.samples_per_period = 64;
  std::vector<double> pair_folds;
  Continue(pair_spec, nullptr, [&](const BranchPoint& p) {
    if (p.event == BranchEvent::kFold) pair_folds.push_back(p.value);
  });
  ASSERT_EQ(pair_folds.size(), 2u);

  SystemContinuationSpec spec;
  spec.system = GearPairAsSystem(testing::PaperModel(5.0, DampingLaw::kLinear, 2000.0));
  spec.start = 2000.0;
  spec.stop = 9000.0;
  spec.max_points = 1000;
  std::vector<double> folds;
  const ContinuationSummary summary = ContinueSystem(spec, nullptr, [&](const SystemBranchPoint& p) {
    if (p.event == BranchEvent::kFold) folds.push_back(p.value);
  });
  EXPECT_EQ(summary.end, BranchEnd::kLeftInterval) << summary.message;
  ASSERT_EQ(folds.size(), 2u);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(folds[i], pair_folds[i], 1e-6 * pair_folds[i]);
  std::printf("[ measured ] folds system %.6f %.6f Hz, pair %.6f %.6f Hz\n", folds[0], folds[1],
              pair_folds[0], pair_folds[1]);
}

}  // namespace
}  // namespace gearrattle::core

namespace gearrattle::core {
namespace {

// Continued in the stop's position at a fixed W, NLvib's orbit is the contact-free one
// until the stop comes down to its amplitude: the grazing is at upper = |Q1(W)| in closed
// form. Below it the orbit impacts and its amplitude follows the stop. 1e-7: bisection
// to 2^-30 of a step (as for the frequency branch's grazings).
TEST(SystemContinuation, InTheStopsPositionGrazesAtTheContactFreeAmplitude) {
  const double w = 0.5;
  const double amplitude = LinearAmplitudeOfQ1(w);
  SystemContinuationSpec spec;
  spec.system = Nlvib(w);
  spec.parameter = ParseSystemParameter("clearances[stop].upper", spec.system, "p");
  spec.start = 1.3 * amplitude;
  spec.stop = 0.7 * amplitude;
  // Started on the contact-free orbit: from rest the transient reaches the stop and the
  // motion settles on a coexisting impacting attractor that does not repeat.
  const Eigen::Vector2cd q = LinearResponse(w);
  spec.steady.initial_q = {q(0).real(), q(1).real()};
  spec.steady.initial_v = {-w * q(0).imag(), -w * q(1).imag()};
  std::vector<SystemBranchPoint> branch;
  const ContinuationSummary summary =
      ContinueSystem(spec, nullptr, [&](const SystemBranchPoint& p) { branch.push_back(p); });
  EXPECT_EQ(summary.end, BranchEnd::kLeftInterval) << summary.message;
  std::vector<double> grazings;
  for (const SystemBranchPoint& p : branch) {
    if (p.event == BranchEvent::kGrazing) grazings.push_back(p.value);
    // Above the grazing q1's amplitude is the contact-free one, whatever the stop.
    if (p.value > amplitude * (1.0 + 1e-6)) {
      EXPECT_NEAR(p.orbit.coordinates[0].max, amplitude, 1e-9) << "upper " << p.value;
      EXPECT_EQ(p.orbit.clearances[0].entries_upper, 0);
    }
    if (p.value < amplitude * (1.0 - 1e-6)) EXPECT_EQ(p.orbit.clearances[0].entries_upper, 1);
  }
  ASSERT_EQ(grazings.size(), 1u);
  EXPECT_NEAR(grazings[0], amplitude, 1e-7);
  std::printf("[ measured ] grazing at upper %.9f, |Q1| %.9f in closed form\n", grazings[0], amplitude);
}

// A branch in a matrix entry is the set of steady states of the systems along it: each
// point, re-solved from rest as a steady state of SystemAt(value), is the same orbit
// (1e-8 of the stop distance: the corrector's 1e-10 of the scaled residual and the
// transient's 1e-13, apart from orbits near |mu| = 1 where both converge slowly).
TEST(SystemContinuation, InAMatrixEntryEachPointIsTheSteadyStateOfItsSystem) {
  SystemContinuationSpec spec;
  spec.system = Nlvib(0.66);
  spec.parameter = ParseSystemParameter("stiffness[0][1]", spec.system, "p");
  EXPECT_EQ(ValueIn(spec.system, spec.parameter), -1.0);
  spec.start = -1.0;
  spec.stop = -0.8;
  spec.max_points = 40;
  std::vector<SystemBranchPoint> branch;
  ContinueSystem(spec, nullptr, [&](const SystemBranchPoint& p) { branch.push_back(p); });
  ASSERT_GT(branch.size(), 5u);
  int compared = 0;
  for (const SystemBranchPoint& p : branch) {
    if (!p.orbit.floquet.stable || std::exp(p.orbit.floquet.multipliers[0].log_modulus) > 0.99) continue;
    const SystemModel at = SystemAt(spec.system, spec.parameter, p.value);
    EXPECT_EQ(at.stiffness[0][1], p.value);
    EXPECT_EQ(at.stiffness[1][0], p.value);  // the mirror: K stays symmetric
    SystemSteadyOptions options;
    const std::vector<double>& z = p.orbit.strobe_states.back();
    options.initial_q = {z[0] + 1e-6, z[1]};  // a push off the orbit, which attracts it
    options.initial_v = {z[2], z[3]};
    options.max_periods = 5000;
    const SystemSteadyResult settled = SolveSystemSteadyState(at, options);
    ASSERT_TRUE(settled.converged()) << settled.message;
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(settled.strobe_states.back()[i], p.orbit.strobe_states.back()[i], 1e-8)
          << "stiffness[0][1] " << p.value << ", entry " << i;
    }
    ++compared;
  }
  EXPECT_GT(compared, 3);
}

TEST(SystemParameter, ParsesEveryPathAndNamesWhatIsWrong) {
  SystemModel s = Nlvib(0.66);
  s.clearances.push_back({"gap", {0.0, 1.0}, 2.0, -2.0, 50.0, 0.1});
  EXPECT_EQ(ToString(ParseSystemParameter("forcing.frequency_hz", s, "p")), "frequency_hz");
  EXPECT_EQ(ToString(ParseSystemParameter("excitation_scale", s, "p")), "excitation_scale");
  EXPECT_EQ(ToString(ParseSystemParameter("clearances[gap].lower", s, "p")), "clearances[1].lower");
  EXPECT_EQ(ToString(ParseSystemParameter("clearances[0].damping", s, "p")), "clearances[0].damping");
  EXPECT_EQ(ToString(ParseSystemParameter("mass[1][0]", s, "p")), "mass[1][0]");
  const SystemParameter damping = ParseSystemParameter("clearances[gap].damping", s, "p");
  EXPECT_EQ(ValueIn(s, damping), 0.1);
  EXPECT_EQ(SystemAt(s, damping, 0.4).clearances[1].damping, 0.4);
  // An omitted matrix is zero: its entry can still be varied.
  s.damping.clear();
  const SystemParameter c01 = ParseSystemParameter("damping[0][1]", s, "p");
  EXPECT_EQ(ValueIn(s, c01), 0.0);
  EXPECT_EQ(SystemAt(s, c01, 0.2).damping[1][0], 0.2);
  // A coordinate's start, by index or name: it leaves the system as it is and sets the
  // entry of the start (the other entries zero when the start was empty).
  const SystemParameter v1 = ParseSystemParameter("initial_state.v[q2]", s, "p");
  EXPECT_EQ(ToString(v1), "initial_state.v[1]");
  EXPECT_EQ(ToString(ParseSystemParameter("initial_state.q[0]", s, "p")), "initial_state.q[0]");
  EXPECT_TRUE(v1.IsInitialState());
  EXPECT_TRUE(std::isnan(ValueIn(s, v1)));
  EXPECT_EQ(SystemAt(s, v1, 3.0).clearances.size(), s.clearances.size());
  std::vector<double> q, v = {0.5, 0.5};
  StartAt(v1, 3.0, 2, &q, &v);
  EXPECT_TRUE(q.empty());
  EXPECT_EQ(v, (std::vector<double>{0.5, 3.0}));
  StartAt(ParseSystemParameter("initial_state.q[1]", s, "p"), -2.0, 2, &q, &v);
  EXPECT_EQ(q, (std::vector<double>{0.0, -2.0}));
  StartAt(damping, 9.0, 2, &q, &v);  // not a start: nothing changes
  EXPECT_EQ(q, (std::vector<double>{0.0, -2.0}));
  // A matrix entry and its mirror set the same number.
  EXPECT_TRUE(ParseSystemParameter("stiffness[0][1]", s, "p")
                  .SetsSameAs(ParseSystemParameter("stiffness[1][0]", s, "p")));
  EXPECT_FALSE(ParseSystemParameter("stiffness[0][1]", s, "p")
                   .SetsSameAs(ParseSystemParameter("damping[1][0]", s, "p")));
  // A branch or a diagram over a start is refused, naming its field.
  SystemContinuationSpec branch;
  branch.system = s;
  branch.parameter = v1;
  branch.start = 0.0;
  branch.stop = 1.0;
  ViolationCollector violations;
  branch.CheckInto(&violations);
  ASSERT_FALSE(violations.empty());
  EXPECT_EQ(violations.violations().front().field, "continuation.system_parameter");
  for (const char* bad : {"clearances[2].upper", "clearances[stop].lower", "clearances[x].upper",
                          "mass[2][0]", "mass[0]", "stiffness[0][1].x", "load_ratio", "",
                          "initial_state.q[2]", "initial_state.x[0]", "initial_state.q[q3]",
                          "initial_state.q[0].x"}) {
    try {
      ParseSystemParameter(bad, s, "inner.system_parameter");
      ADD_FAILURE() << "accepted " << bad;
    } catch (const InvalidInputError& e) {
      EXPECT_EQ(e.violations().front().field, "inner.system_parameter") << bad;
    }
  }
}

// An end of the interval where the system is not valid is named as that end.
TEST(SystemContinuation, AnEndWhereTheSystemIsNotValidIsNamed) {
  SystemContinuationSpec spec;
  spec.system = Nlvib(0.66);
  spec.parameter = ParseSystemParameter("mass[0][1]", spec.system, "p");
  spec.start = 0.0;
  spec.stop = 2.0;  // M = [[1, 2], [2, 1]] is indefinite
  try {
    ValidateSystemContinuation(spec);
    FAIL() << "accepted";
  } catch (const InvalidInputError& e) {
    ASSERT_EQ(e.violations().size(), 1u);
    EXPECT_EQ(e.violations().front().field, "continuation.stop");
    EXPECT_NE(e.violations().front().requirement.find("system.mass"), std::string::npos);
  }
}

}  // namespace
}  // namespace gearrattle::core
