// The CVODE solver against the exact piecewise solver, through the public API: steady
// states over every impact status, both damping laws and both CVODE methods, and time
// histories. The exact solver is the reference (it converges to the last bits); the
// tolerances below are derived from CVODE's tolerances at their defaults
// (CvodeOptions: rtol = 1e-10, atol_x = 1e-15 m, atol_v = atol_x w_n = 3.9e-11 m/s),
// and each comment gives the worst agreement measured when the test was written.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "gearrattle/cancellation.h"
#include "gearrattle/model.h"
#include "gearrattle/simulate.h"
#include "gearrattle/steady_state.h"

namespace gearrattle::core {
namespace {

// Strobe point x = x(n T), which sits in quasi-static driving contact for every
// impacting case here. Errors made earlier in the period decay there at zeta w_n
// (1 / (zeta w_n) = 0.5 ms), so what is left at the strobe is about the local error
// per step, rtol |x| + atol_x = 7e-15 m, times the 50 to 100 steps (h = 5 to 10 us) of
// that last decay time: ~5e-13 m. Measured worst: 2.9e-13 m (BDF, GSND, alpha 0.5).
constexpr double kStrobeTolerance_m = 1e-12;

// Extremes of x, relative to b. The least accurate extreme is the turning point of a
// long free flight, where |v| is small and its error is set by atol_v rather than by
// rtol: 3.9e-11 m/s over a flight of up to T / 2 = 25 ms gives ~1e-12 m, and BDF's
// larger error constants a few times that. Measured worst: 3.0e-12 m = 6.1e-8 b (BDF,
// GSND, alpha 0.996, the free-flight minimum); Adams stays below 4e-9 b. Contact
// extremes agree to ~1e-10 b.
constexpr double kExtremeTolerance_b = 1e-7;

// With no contact the motion is free flight throughout, and free flight is neutrally
// stable in x (the equation does not contain x; under GSND not v either), so the
// integration error is never damped out: it grows by about atol_v T = 2e-12 m per
// period (measured up to 4.8e-12 m per period, BDF). The default repetition test of
// 1e-13 m is then met only by chance (BDF, GSLD: not within 2000 periods), so these
// cases repeat to within a few periods' drift, and both the strobe point and the
// extremes, reached after three periods (convergence at n = 2, then the orbit), are
// compared to within ten periods' drift. Measured worst: strobe 5.4e-12 m, extremes
// 8.6e-12 m (1.7e-7 b, GSND, BDF).
constexpr double kNeutralRepetition_m = 1e-11;
constexpr double kNeutralTolerance_m = 2e-11;

struct Case {
  std::string name;
  GearPairSpec gear;
  LoadingSpec loading;
  DampingLaw law = DampingLaw::kNonlinear;
  CvodeMethod method = CvodeMethod::kAdams;
  State initial;
  ImpactStatus expected = ImpactStatus::kDoubleSided;
  bool neutral = false;  // no contact: see kNeutralRepetition_m
};

std::string Describe(DampingLaw law, CvodeMethod method) {
  return std::string(law == DampingLaw::kNonlinear ? "GSND" : "GSLD") + "/" +
         std::string(ToString(method));
}

// The paper's gear pair at load ratio alpha (a negative alpha loads the coast side).
std::vector<Case> LoadRatioCases(double alpha, ImpactStatus expected) {
  std::vector<Case> cases;
  for (DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    for (CvodeMethod method : {CvodeMethod::kAdams, CvodeMethod::kBdf}) {
      Case c;
      c.name = "alpha " + std::to_string(alpha) + " " + Describe(law, method);
      c.loading.mean_force_n = alpha > 0.0 ? 600.0 : -600.0;
      c.loading.load_ratio = alpha;
      c.law = law;
      c.method = method;
      c.expected = expected;
      cases.push_back(c);
    }
  }
  return cases;
}

Model ModelOf(const Case& c) { return ResolveModel(c.gear, c.loading, c.law).model; }

SteadyStateOptions CvodeSteadyOptions(const Case& c) {
  SteadyStateOptions options;
  options.initial_state = c.initial;
  options.solver.kind = SolverKind::kCvode;
  options.solver.cvode.method = c.method;
  if (c.neutral) options.x_tolerance_m = kNeutralRepetition_m;
  return options;
}

void ExpectSteadyStatesAgree(const Case& c) {
  SCOPED_TRACE(c.name);
  const Model model = ModelOf(c);
  const double b = model.half_backlash_m;
  SteadyStateOptions exact_options;
  exact_options.initial_state = c.initial;
  const SteadyStateResult exact = SolveSteadyState(model, exact_options);
  const SteadyStateResult cvode = SolveSteadyState(model, CvodeSteadyOptions(c));
  ASSERT_TRUE(exact.converged()) << exact.BriefReport();
  ASSERT_TRUE(cvode.converged()) << cvode.BriefReport();

  // The case covers the status it is meant to, and both solvers see it.
  EXPECT_EQ(exact.metrics.status, c.expected) << ToString(exact.metrics.status);
  EXPECT_EQ(cvode.metrics.status, exact.metrics.status) << ToString(cvode.metrics.status);
  // Bounce trains are counted entry by entry; a lost or invented bounce is a bug.
  EXPECT_EQ(cvode.metrics.entries_driving, exact.metrics.entries_driving);
  EXPECT_EQ(cvode.metrics.entries_driven, exact.metrics.entries_driven);
  EXPECT_EQ(cvode.multiplicity, exact.multiplicity);

  const double strobe_error =
      std::abs(cvode.poincare_points.back().x_m - exact.poincare_points.back().x_m);
  const double x_max_error = std::abs(cvode.metrics.x_max_m - exact.metrics.x_max_m) / b;
  const double x_min_error = std::abs(cvode.metrics.x_min_m - exact.metrics.x_min_m) / b;
  EXPECT_LE(strobe_error, c.neutral ? kNeutralTolerance_m : kStrobeTolerance_m);
  const double extreme_tolerance_b = c.neutral ? kNeutralTolerance_m / b : kExtremeTolerance_b;
  EXPECT_LE(x_max_error, extreme_tolerance_b);
  EXPECT_LE(x_min_error, extreme_tolerance_b);
  std::printf("[ measured ] %-34s %-20s entries %d/%d  strobe %.1e m  x_max %.1e b  x_min %.1e b\n",
              c.name.c_str(), std::string(ToString(cvode.metrics.status)).c_str(),
              cvode.metrics.entries_driving, cvode.metrics.entries_driven, strobe_error,
              x_max_error, x_min_error);
}

TEST(CvodeSolver, MatchesExactSolverOnDoubleSidedImpacts) {
  for (double alpha : {0.5, 0.8}) {
    for (const Case& c : LoadRatioCases(alpha, ImpactStatus::kDoubleSided)) {
      ExpectSteadyStatesAgree(c);
    }
  }
}

TEST(CvodeSolver, MatchesExactSolverOnSingleSidedImpactsOnTheDrivingSide) {
  for (const Case& c : LoadRatioCases(0.996, ImpactStatus::kSingleSidedDriving)) {
    ExpectSteadyStatesAgree(c);
  }
}

TEST(CvodeSolver, MatchesExactSolverOnSingleSidedImpactsOnTheDrivenSideUnderNegativeLoad) {
  for (const Case& c : LoadRatioCases(-0.996, ImpactStatus::kSingleSidedDriven)) {
    ExpectSteadyStatesAgree(c);
  }
}

TEST(CvodeSolver, MatchesExactSolverWhenTheTeethNeverSeparate) {
  for (const Case& c : LoadRatioCases(2.0, ImpactStatus::kNonImpact)) {
    ExpectSteadyStatesAgree(c);
  }
}

// Just below the GSND double-sided threshold (alpha = 0.99387) the orbit dips 0.3 um
// (0.6 % of b) past -b once per period: one driven-side entry that a solver looking
// only at the signs of x + b at its step ends can step over.
TEST(CvodeSolver, MatchesExactSolverOnAnOrbitThatBarelyReachesTheDrivenSide) {
  for (CvodeMethod method : {CvodeMethod::kAdams, CvodeMethod::kBdf}) {
    Case c;
    c.name = "alpha 0.99385 " + Describe(DampingLaw::kNonlinear, method);
    c.loading.load_ratio = 0.99385;
    c.method = method;
    c.expected = ImpactStatus::kDoubleSided;
    ExpectSteadyStatesAgree(c);
  }
}

TEST(CvodeSolver, MatchesExactSolverWhenTheTeethNeverTouch) {
  // GSLD, no mean load: from rest the motion settles on x = X0 + A sin(w t + psi) with
  // A = F_p / (m w sqrt(w^2 + (c/m)^2)) = 0.31 mm and an offset X0 ~ A set by the
  // initial state, so x stays in [0, 0.63 mm], inside b = 1 mm.
  for (CvodeMethod method : {CvodeMethod::kAdams, CvodeMethod::kBdf}) {
    Case c;
    c.name = "no contact " + Describe(DampingLaw::kLinear, method);
    c.gear.half_backlash_m = 1e-3;
    c.loading.mean_force_n = 0.0;
    c.loading.force_amplitude_n = 10.0;
    c.law = DampingLaw::kLinear;
    c.method = method;
    c.expected = ImpactStatus::kNoContact;
    c.neutral = true;
    ExpectSteadyStatesAgree(c);
  }
  // GSND: free flight is undamped, so from rest the mean velocity would carry the
  // teeth into contact; with v(0) = -F_p / (m w) the motion is the drift-free
  // x = -(F_p / (m w^2)) sin(w t), amplitude 20 um < b = 50 um.
  for (CvodeMethod method : {CvodeMethod::kAdams, CvodeMethod::kBdf}) {
    Case c;
    c.name = "no contact " + Describe(DampingLaw::kNonlinear, method);
    c.loading.mean_force_n = 0.0;
    c.loading.force_amplitude_n = 0.02;
    c.law = DampingLaw::kNonlinear;
    c.method = method;
    const Model model = ModelOf(c);
    c.initial.v_m_s = -model.force_amplitude_n / (model.mass_kg * model.omega_rad_s);
    c.expected = ImpactStatus::kNoContact;
    c.neutral = true;
    ExpectSteadyStatesAgree(c);
  }
}

// ---------------------------------------------------------------------------------
// Time histories.

struct History {
  SimulationSummary summary;
  CollectingSink sink;
};

History Integrate(const Model& model, SimulationOptions options) {
  History history;
  history.summary = Simulate(model, options, &history.sink);
  return history;
}

// From rest the transient of the default pair at alpha = 0.5 is a sequence of bounce
// trains on both sides, with long free flights in the first period. The sample errors
// are those of the integration: atol_v integrated over the 0.1 s run is 3.9e-11 m/s x
// 0.1 s = 4e-12 m, and BDF's error constants are a few times Adams' (as in the steady
// cases), so 2e-11 m (4e-7 b). Measured worst: 6.2e-12 m (BDF), 5.2e-13 m (Adams).
// Event times: a state error dx shifts a crossing by dx / |v|; with dx ~ 1e-12 m and
// the slowest crossings (the shallow contacts below) at |v| ~ 1e-4 m/s that is 1e-8 s.
// Measured worst: 7.9e-10 s (BDF, shallow contacts), 6.5e-11 s on the default pair.
constexpr double kHistoryTolerance_m = 2e-11;
constexpr double kEventTimeTolerance_s = 1e-8;

void ExpectHistoriesAgree(const History& exact, const History& cvode, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(exact.summary.outcome, RunOutcome::kCompleted) << exact.summary.BriefReport();
  ASSERT_EQ(cvode.summary.outcome, RunOutcome::kCompleted) << cvode.summary.BriefReport();
  const SampleBlock& e = exact.sink.samples;
  const SampleBlock& v = cvode.sink.samples;
  ASSERT_EQ(v.size(), e.size());
  double worst_x = 0.0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    ASSERT_EQ(v.t_s[i], e.t_s[i]) << "sample " << i;  // the same requested times
    worst_x = std::max(worst_x, std::abs(v.x_m[i] - e.x_m[i]));
  }
  EXPECT_LE(worst_x, kHistoryTolerance_m);

  ASSERT_EQ(cvode.sink.events.size(), exact.sink.events.size());
  double worst_t = 0.0;
  for (std::size_t i = 0; i < exact.sink.events.size(); ++i) {
    const ContactEvent& ee = exact.sink.events[i];
    const ContactEvent& ve = cvode.sink.events[i];
    EXPECT_EQ(ve.side, ee.side) << "event " << i;
    EXPECT_EQ(ve.transition, ee.transition) << "event " << i;
    worst_t = std::max(worst_t, std::abs(ve.t_s - ee.t_s));
  }
  EXPECT_LE(worst_t, kEventTimeTolerance_s);
  std::printf("[ measured ] %-40s %zu samples, %zu events: x %.1e m, event t %.1e s\n",
              what.c_str(), e.size(), exact.sink.events.size(), worst_x, worst_t);
}

TEST(CvodeSolver, ReproducesTheExactTimeHistoryAtFixedSampleTimes) {
  LoadingSpec loading;
  loading.load_ratio = 0.5;
  const Model model = ResolveModel(GearPairSpec{}, loading, DampingLaw::kNonlinear).model;
  SimulationOptions options;
  options.t_end_s = 2.0 * model.Period();
  options.sample_dt_s = 1e-5;
  // Extra times: exactly on a period boundary (which belongs to the next period) and
  // inside a bounce train.
  options.sample_times_s = {model.Period(), 0.0123456789};
  std::sort(options.sample_times_s.begin(), options.sample_times_s.end());
  const History exact = Integrate(model, options);
  for (CvodeMethod method : {CvodeMethod::kAdams, CvodeMethod::kBdf}) {
    options.solver.kind = SolverKind::kCvode;
    options.solver.cvode.method = method;
    ExpectHistoriesAgree(exact, Integrate(model, options),
                         "alpha 0.5 " + Describe(DampingLaw::kNonlinear, method));
  }
}

// At alpha = 0.99386 and 0.993872 (GSND) the transient touches the driven side in
// contacts that begin and end within a single CVODE step: free-flight steps reach
// 0.17 ms there, and the free flight, continued through the contact, would turn
// around only 0.05 to 0.6 um past -b. Without the check of the dense output for
// turning points beyond the boundary, BDF loses the first of them at t = 39 ms and the
// event sequence diverges (191 events instead of 211 over ten periods).
TEST(CvodeSolver, KeepsContactsThatBeginAndEndWithinOneIntegratorStep) {
  for (double alpha : {0.99386, 0.993872}) {
    LoadingSpec loading;
    loading.load_ratio = alpha;
    const Model model = ResolveModel(GearPairSpec{}, loading, DampingLaw::kNonlinear).model;
    SimulationOptions options;
    options.t_end_s = 10.0 * model.Period();
    const History exact = Integrate(model, options);
    for (CvodeMethod method : {CvodeMethod::kAdams, CvodeMethod::kBdf}) {
      options.solver.kind = SolverKind::kCvode;
      options.solver.cvode.method = method;
      ExpectHistoriesAgree(exact, Integrate(model, options),
                           "alpha " + std::to_string(alpha) + " " +
                               Describe(DampingLaw::kNonlinear, method));
    }
  }
}

// ---------------------------------------------------------------------------------
// Outcomes other than success, and the counters.

Model DefaultModel() {
  LoadingSpec loading;
  loading.load_ratio = 0.5;
  return ResolveModel(GearPairSpec{}, loading, DampingLaw::kNonlinear).model;
}

TEST(CvodeSolver, ReportsAStepBudgetOverrunAsSolverFailureWithAMessage) {
  // A period at the defaults takes ~7000 steps; 100 cannot do.
  SimulationOptions options;
  options.solver.kind = SolverKind::kCvode;
  options.solver.cvode.max_steps_per_period = 100;
  CollectingSink sink;
  const SimulationSummary summary = Simulate(DefaultModel(), options, &sink);
  EXPECT_EQ(summary.outcome, RunOutcome::kSolverFailure);
  EXPECT_NE(summary.message.find("max_steps_per_period"), std::string::npos) << summary.message;

  SteadyStateOptions steady;
  steady.solver = options.solver;
  const SteadyStateResult result = SolveSteadyState(DefaultModel(), steady);
  EXPECT_EQ(result.outcome, SteadyOutcome::kSolverFailure);
  EXPECT_FALSE(result.message.empty());
}

TEST(CvodeSolver, StopsWhenCancelled) {
  CancellationToken token;
  token.Cancel();
  SimulationOptions options;
  options.solver.kind = SolverKind::kCvode;
  CollectingSink sink;
  EXPECT_EQ(Simulate(DefaultModel(), options, &sink, &token).outcome, RunOutcome::kCancelled);
  SteadyStateOptions steady;
  steady.solver = options.solver;
  EXPECT_EQ(SolveSteadyState(DefaultModel(), steady, &token).outcome, SteadyOutcome::kCancelled);
}

TEST(CvodeSolver, AccumulatesItsCountersOverRestarts) {
  // CVODE zeroes its own counters at every restart (each switch and each period), so
  // counters that were not accumulated would show only the last arc's work.
  const Model model = DefaultModel();
  SimulationOptions options;
  options.solver.kind = SolverKind::kCvode;
  options.t_end_s = model.Period();
  CollectingSink sink_one, sink_two;
  const SolverStatistics one = Simulate(model, options, &sink_one).statistics;
  options.t_end_s = 2.0 * model.Period();
  const SolverStatistics two = Simulate(model, options, &sink_two).statistics;
  // The first period has more bounces than the second (the transient), so two periods
  // cost between 1.5 and 2.5 times one.
  EXPECT_GT(two.steps, 3 * one.steps / 2);
  EXPECT_LT(two.steps, 5 * one.steps / 2);
  EXPECT_GT(one.steps, 1000);
  EXPECT_GE(one.rhs_evaluations, one.steps);
  // Every contact event ends an arc, and the last arc ends at t_end. At the defaults
  // every switch is found by CVODE's root finder (none by the grazing check), and
  // there are more root returns besides (boundary roots that are not switches).
  const auto events = static_cast<std::int64_t>(sink_one.events.size());
  EXPECT_EQ(one.segments, events + 1);
  EXPECT_GE(one.root_returns, events);
}

// Found by tests/fuzz/fuzz_solvers: on the quantized plateau of the acceleration root
// (quasi-static driven contact, loose rtol) CVODE's root finder interpolated to t = inf
// and then looped on NaN inside one CVode call, where no cancellation reaches. It must
// return; a solver failure is an acceptable outcome for such settings, a hang is not
// (without the fix this test never ends and ctest's timeout fails it).
TEST(CvodeSolver, ReturnsWhenTheRootFinderLosesItsBracketOnAPlateau) {
  Model model;
  model.mass_kg = 0.32283332489558891;
  model.half_backlash_m = 7.3827436729611008e-05;
  model.stiffness_n_per_m = 2111643.1227197195;
  model.damping_n_s_per_m = 69.653591361963521;
  model.mean_force_n = -0.089574126510895774;
  model.force_amplitude_n = 0.00023549383653890328;
  model.omega_rad_s = 132.54178385867829;
  model.phase_rad = -0.40399646267625755;
  model.damping_law = DampingLaw::kLinear;
  SteadyStateOptions options;
  options.solver.kind = SolverKind::kCvode;
  options.solver.cvode.relative_tolerance = 7.9476660093808372e-05;
  options.solver.cvode.absolute_tolerance_m = 5.5682789834899129e-14;
  options.initial_state = {-0.00022580300880268756, -0.42780725488566251};
  options.max_periods = 22;
  options.max_multiplicity = 4;
  options.samples_per_period = 57;
  options.x_tolerance_m = 1e-11;
  const SteadyStateResult result = SolveSteadyState(model, options);
  EXPECT_TRUE(result.outcome == SteadyOutcome::kConverged ||
              result.outcome == SteadyOutcome::kSolverFailure)
      << result.BriefReport();
  for (const State& p : result.poincare_points) {
    EXPECT_TRUE(std::isfinite(p.x_m) && std::isfinite(p.v_m_s));
  }
}

}  // namespace
}  // namespace gearrattle::core
