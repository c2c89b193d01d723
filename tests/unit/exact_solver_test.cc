// Behaviour of the exact solver: grazing, bounce trains, sampling, determinism,
// cancellation and long runs.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <thread>

#include "gearrattle/simulate.h"
#include "gearrattle/steady_state.h"
#include "contact_motion.h"
#include "gearrattle/input_error.h"
#include "orbit_observer.h"
#include "propagator.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

using testing::PaperModel;

class EventRecorder : public internal::PropagationObserver {
 public:
  void OnContactEvent(const ContactEvent& event) override { events.push_back(event); }
  std::vector<ContactEvent> events;
};

// Free flight under an (almost) constant force F_m pushing towards +b, launched from
// x = 0 towards -b so that its turning point lies at -b (1 + depth). A scan that only
// compares the signs of x + b at its steps sees x > -b at both ends and misses the touch.
std::vector<ContactEvent> LaunchTowardsDrivenSide(double depth) {
  Model model = PaperModel(0.5, DampingLaw::kNonlinear);
  model.force_amplitude_n = 1e-18;  // leaves F = F_m to ~1e-21 relative
  const double a = model.mean_force_n / model.mass_kg;
  const double v0 = -std::sqrt(2.0 * a * model.half_backlash_m * (1.0 + depth));
  auto propagator = internal::MakeExactPropagator(model);
  internal::PhaseState state{{0.0, v0}, Region::kFreeFlight};
  EventRecorder recorder;
  EXPECT_EQ(propagator->Advance(0, 0.0, 0.25 * model.Period(), &state, &recorder, nullptr),
            RunOutcome::kCompleted);
  return recorder.events;
}

// depth 1e-12 b is 5e-17 m: ~10^4 times the rounding of x near -b, far below any step.
TEST(ExactSolver, DetectsAGrazingTouchThatReachesTheBoundary) {
  const auto events = LaunchTowardsDrivenSide(+1e-12);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.front().side, ContactSide::kDriven);
  EXPECT_EQ(events.front().transition, ContactTransition::kEnter);
}

TEST(ExactSolver, DoesNotInventATouchThatFallsJustShort) {
  const auto events = LaunchTowardsDrivenSide(-1e-12);
  ASSERT_FALSE(events.empty());  // it flies back up and lands on the driving side
  EXPECT_EQ(events.front().side, ContactSide::kDriving);
}

// Bounce trains: every entry is counted, events alternate enter/leave on a side, entry
// velocities point into the contact, and samples lie in the region they are tagged with.
TEST(ExactSolver, RecordsBounceTrainsConsistently) {
  const Model model = PaperModel(0.5, DampingLaw::kNonlinear);
  SimulationOptions options;
  options.t_end_s = 5 * model.Period();
  options.sample_dt_s = 1e-5;
  CollectingSink sink;
  ASSERT_EQ(Simulate(model, options, &sink).outcome, RunOutcome::kCompleted);
  ASSERT_GT(sink.events.size(), 40u);  // 15 entries per period at these defaults
  for (std::size_t i = 0; i < sink.events.size(); ++i) {
    const ContactEvent& e = sink.events[i];
    if (i > 0) {
      EXPECT_GT(e.t_s, sink.events[i - 1].t_s);
      EXPECT_NE(e.transition, sink.events[i - 1].transition);
    }
    if (e.transition == ContactTransition::kEnter) {
      EXPECT_EQ(e.v_m_s > 0.0, e.side == ContactSide::kDriving) << i;
    } else {
      EXPECT_EQ(sink.events[i - 1].side, e.side);
    }
  }
  const double b = model.half_backlash_m;
  // Samples sit at least within rounding (1e-12 b) of their region.
  for (std::size_t i = 0; i < sink.samples.size(); ++i) {
    const double x = sink.samples.x_m[i];
    switch (static_cast<Region>(sink.samples.region[i])) {
      case Region::kDrivingContact: EXPECT_GE(x, b * (1 - 1e-12)); break;
      case Region::kDrivenContact: EXPECT_LE(x, -b * (1 - 1e-12)); break;
      case Region::kFreeFlight: EXPECT_LE(std::abs(x), b * (1 + 1e-12)); break;
    }
  }
}

TEST(ExactSolver, SamplesAtTheFixedStepAndRequestedTimesOnceEach) {
  const Model model = PaperModel(0.996, DampingLaw::kLinear);
  SimulationOptions options;
  options.t_end_s = 0.01;
  options.sample_dt_s = 1e-3;
  options.sample_times_s = {0.0, 0.0025, 0.003, 0.01};  // 0, 0.003 and 0.01 are on the grid
  CollectingSink sink;
  const SimulationSummary summary = Simulate(model, options, &sink);
  ASSERT_EQ(summary.outcome, RunOutcome::kCompleted);
  ASSERT_EQ(sink.samples.size(), 12u);  // 11 grid points plus 0.0025
  EXPECT_EQ(summary.samples_written, 12);
  for (std::size_t i = 1; i < sink.samples.size(); ++i) {
    EXPECT_LT(sink.samples.t_s[i - 1], sink.samples.t_s[i]);
  }
  EXPECT_EQ(sink.samples.t_s.back(), 0.01);
  EXPECT_EQ(sink.samples.x_m.front(), 0.0);  // the initial state itself
}

class BlockSizeSink : public TrajectorySink {
 public:
  void OnSamples(const SampleBlock& block) override {
    largest = std::max(largest, block.size());
    total += block.size();
  }
  void OnContactEvent(const ContactEvent&) override {}
  std::size_t largest = 0, total = 0;
};

// Memory does not grow with the run: the sink never sees more than one block at a time.
TEST(ExactSolver, StreamsLongRunsInBoundedBlocks) {
  const Model model = PaperModel(0.5, DampingLaw::kNonlinear);
  SimulationOptions options;
  options.t_end_s = 20 * model.Period();
  options.sample_dt_s = 1e-6;
  options.block_size = 1000;
  BlockSizeSink sink;
  const SimulationSummary summary = Simulate(model, options, &sink);
  ASSERT_EQ(summary.outcome, RunOutcome::kCompleted);
  EXPECT_LE(sink.largest, 1000u);
  EXPECT_EQ(sink.total, 1000001u);
}

// Time is kept inside the forcing period, so a long run lands on the steady orbit's
// strobe point: both are iterates of the same contracting map.
TEST(ExactSolver, LongRunReachesTheSteadyStrobePoint) {
  const Model model = PaperModel(0.5, DampingLaw::kLinear);
  SimulationOptions options;
  options.t_end_s = 1000 * model.Period();
  CollectingSink sink;
  const SimulationSummary summary = Simulate(model, options, &sink);
  SteadyStateOptions steady;
  steady.keep_orbit_samples = false;
  const SteadyStateResult r = SolveSteadyState(model, steady);
  ASSERT_TRUE(r.converged());
  // The map converges to the last bits (1e-17 m criterion); allow 1e-15 m for the
  // bits that a fixed point of a floating-point map may still cycle through.
  EXPECT_NEAR(summary.final_state.x_m, r.poincare_points.back().x_m, 1e-15);
  EXPECT_NEAR(summary.final_state.v_m_s, r.poincare_points.back().v_m_s,
              1e-15 * model.NaturalFrequency());
}

TEST(ExactSolver, IsBitwiseDeterministic) {
  const Model model = PaperModel(0.9, DampingLaw::kNonlinear, 10.0);
  SimulationOptions options;
  options.t_end_s = 0.3;
  options.sample_dt_s = 1e-5;
  CollectingSink first, second;
  Simulate(model, options, &first);
  Simulate(model, options, &second);
  ASSERT_EQ(first.samples.size(), second.samples.size());
  EXPECT_EQ(0, std::memcmp(first.samples.x_m.data(), second.samples.x_m.data(),
                           first.samples.size() * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(first.samples.a_m_s2.data(), second.samples.a_m_s2.data(),
                           first.samples.size() * sizeof(double)));
  ASSERT_EQ(first.events.size(), second.events.size());
}

TEST(ExactSolver, StopsWhenCancelledBeforeStarting) {
  const Model model = PaperModel(0.5, DampingLaw::kNonlinear);
  CancellationToken token;
  token.Cancel();
  SimulationOptions options;
  options.t_end_s = 100.0;
  CollectingSink sink;
  EXPECT_EQ(Simulate(model, options, &sink, &token).outcome, RunOutcome::kCancelled);
  EXPECT_EQ(SolveSteadyState(model, SteadyStateOptions{}, &token).outcome,
            SteadyOutcome::kCancelled);
}

TEST(ExactSolver, StopsWhenCancelledWhileRunning) {
  const Model model = PaperModel(0.5, DampingLaw::kNonlinear);
  SimulationOptions options;
  options.t_end_s = 1e5;  // hours of work if it ran to the end
  CollectingSink sink;
  CancellationToken token;
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    token.Cancel();
  });
  const SimulationSummary summary = Simulate(model, options, &sink, &token);
  canceller.join();
  EXPECT_EQ(summary.outcome, RunOutcome::kCancelled);
  EXPECT_LT(summary.t_reached_s, options.t_end_s);
}

// A state that starts exactly on a boundary moves by its velocity, not by its position.
TEST(ExactSolver, StartsOnABoundaryInTheRegionItsVelocityPointsTo) {
  const Model model = PaperModel(0.5, DampingLaw::kNonlinear);
  const double b = model.half_backlash_m;
  EXPECT_EQ(internal::InitialRegion(model, {b, 0.1}, 0.0), Region::kDrivingContact);
  EXPECT_EQ(internal::InitialRegion(model, {b, -0.1}, 0.0), Region::kFreeFlight);
  EXPECT_EQ(internal::InitialRegion(model, {-b, -0.1}, 0.0), Region::kDrivenContact);
  EXPECT_EQ(internal::InitialRegion(model, {-b, 0.1}, 0.0), Region::kFreeFlight);
  // At rest on the driving boundary the force (F_m > 0) pushes into contact.
  EXPECT_EQ(internal::InitialRegion(model, {b, 0.0}, 0.0), Region::kDrivingContact);
  // And leaving from there must not teleport across the gap: the first event is a
  // leave on the driving side, not an entry on the driven side.
  SimulationOptions options;
  options.initial_state = {b, -0.1};
  options.t_end_s = 1e-3;
  CollectingSink sink;
  Simulate(model, options, &sink);
  ASSERT_FALSE(sink.events.empty());
  EXPECT_FALSE(sink.events.front().side == ContactSide::kDriven &&
               sink.events.front().t_s < 1e-9);
}

TEST(SteadyState, ReportsNotConvergedWhenThePeriodCapIsTooSmall) {
  // Near w_n / 2 the map contracts slowly (docs/model.md): 3 periods cannot settle it.
  const Model at_defaults = PaperModel(2.0, DampingLaw::kLinear);
  const Model model = PaperModel(2.0, DampingLaw::kLinear,
                                 at_defaults.NaturalFrequency() / (4.0 * M_PI));
  SteadyStateOptions options;
  options.max_periods = 3;
  const SteadyStateResult r = SolveSteadyState(model, options);
  EXPECT_EQ(r.outcome, SteadyOutcome::kNotConverged);
  EXPECT_FALSE(r.message.empty());
  EXPECT_EQ(r.periods_to_converge, -1);
}

TEST(SteadyState, OrbitSamplesCoverThePeriodAndCloseOnTheStrobePoint) {
  const Model model = PaperModel(0.5, DampingLaw::kNonlinear);
  SteadyStateOptions options;
  options.samples_per_period = 500;
  options.compute_envelopes = true;
  const SteadyStateResult r = SolveSteadyState(model, options);
  ASSERT_TRUE(r.converged());
  ASSERT_EQ(r.orbit.size(), 501u);
  EXPECT_EQ(r.orbit.t_s.front(), 0.0);
  EXPECT_DOUBLE_EQ(r.orbit.t_s.back(), model.Period());
  // The orbit ends on the strobe point x_n, the state it reached, and (being periodic)
  // starts on it to the map's convergence tolerance, 1e-17 m: it is the period walked
  // from x_(n-1) (steady_state.cc, OrbitForecast).
  EXPECT_EQ(r.orbit.x_m.back(), r.poincare_points.back().x_m);
  EXPECT_NEAR(r.orbit.x_m.front(), r.poincare_points.back().x_m, 1e-17);
  // Extremes bound every sample.
  for (std::size_t i = 0; i < r.orbit.size(); ++i) {
    EXPECT_LE(r.orbit.x_m[i], r.metrics.x_max_m);
    EXPECT_GE(r.orbit.a_m_s2[i], r.metrics.a_min_m_s2);
  }
  const double fractions = r.metrics.fraction_driving_contact + r.metrics.fraction_free_flight +
                           r.metrics.fraction_driven_contact;
  EXPECT_NEAR(fractions, 1.0, 1e-12);  // sums of arc lengths in one period
  EXPECT_EQ(r.metrics.impact_velocities_driving_m_s.size(),
            static_cast<std::size_t>(r.metrics.entries_driving));
  EXPECT_FALSE(r.metrics.x_envelope.empty());
  EXPECT_NEAR(r.metrics.peak_stiffness_force_n,
              model.stiffness_n_per_m * (r.metrics.x_max_m - model.half_backlash_m), 1e-9);
}

}  // namespace
}  // namespace gearrattle::core

namespace gearrattle::core {
namespace {

// The envelope alternates maxima and minima of x, each a true local extremum of the
// orbit samples around it.
TEST(SteadyState, EnvelopeAlternatesMaximaAndMinima) {
  const Model model = testing::PaperModel(0.5, DampingLaw::kNonlinear);
  SteadyStateOptions options;
  options.compute_envelopes = true;
  const SteadyStateResult r = SolveSteadyState(model, options);
  ASSERT_TRUE(r.converged());
  const auto& env = r.metrics.x_envelope;
  ASSERT_GT(env.size(), 10u);
  for (std::size_t i = 1; i < env.size(); ++i) {
    EXPECT_NE(env[i].is_maximum, env[i - 1].is_maximum) << i;
    EXPECT_EQ(env[i].is_maximum, env[i].value > env[i - 1].value) << i;
  }
  const auto& a_env = r.metrics.a_envelope;
  ASSERT_GT(a_env.size(), 10u);
  int maxima = 0;
  for (const Extremum& e : a_env) maxima += e.is_maximum ? 1 : 0;
  EXPECT_GT(maxima, 0);
  EXPECT_LT(maxima, static_cast<int>(a_env.size()));
}

}  // namespace
}  // namespace gearrattle::core

// Regressions from the numerical review (docs/validation.md lists them).

namespace gearrattle::core {
namespace {

// A free flight that starts on the driving boundary at rest (or leaving by less than
// rounding) while the force pushes back in must re-enter contact at once, not fly on
// through the tooth.
TEST(ExactSolverReview, FreeFlightStartingOnTheBoundaryWithTheForceOutwardReentersContact) {
  const Model model = testing::PaperModel(0.5, DampingLaw::kNonlinear);
  const double b = model.half_backlash_m;
  const double tau = 0.25 * model.Period();  // phase pi/2: F = F_m + F_p > 0
  for (double v0 : {0.0, -1e-12, -1e-9}) {
    auto propagator = internal::MakeExactPropagator(model);
    internal::PhaseState state{{b, v0}, Region::kFreeFlight};
    EventRecorder recorder;
    ASSERT_EQ(propagator->Advance(0, tau, tau + 1e-4, &state, &recorder, nullptr),
              RunOutcome::kCompleted);
    ASSERT_FALSE(recorder.events.empty()) << v0;
    EXPECT_EQ(recorder.events.front().transition, ContactTransition::kEnter);
    EXPECT_EQ(state.region, Region::kDrivingContact) << v0;
    EXPECT_GE(state.state.x_m, b) << v0;
  }
}

// In contact, a bounce that leaves and returns between two search points (three
// crossings close together, near F = 0) is found crossing by crossing. The state is
// built by running the contact closed form backwards from a point that just touches b.
TEST(ExactSolverReview, FindsEveryCrossingOfAShortBounceInsideOneSearchStep) {
  const Model model = testing::PaperModel(0.5, DampingLaw::kNonlinear);
  const internal::ContactConstants constants(model);
  const double b = model.half_backlash_m;
  const double w = model.omega_rad_s;
  const double tau_star = (7.0 * M_PI / 6.0) / w;  // F = 600 - 1200 / 2 = 0 there
  const double step = M_PI / (8.0 * constants.damped_frequency);
  for (double eps : {1e-7, 1e-6}) {
    for (double fraction : {0.5, 0.7, 0.99}) {
      const internal::ContactMotion anchor(model, constants, +1, w * tau_star, b, eps, tau_star);
      const double back = fraction * step;
      const internal::Kinematics start = anchor.At(-back);
      ASSERT_GE(start.x, b);
      // Brute force on the closed form: sign changes of x - b on a fine grid.
      const internal::ContactMotion motion(model, constants, +1, w * (tau_star - back),
                                           start.x, start.v, tau_star - back);
      int crossings = 0;
      double previous = start.x - b;
      for (int i = 1; i <= 30000; ++i) {
        const double g = motion.At(3.0 * step * i / 30000).x - b;
        if ((g < 0.0) != (previous < 0.0)) ++crossings;
        previous = g;
      }
      ASSERT_EQ(crossings, 3) << eps << " " << fraction;
      auto propagator = internal::MakeExactPropagator(model);
      internal::PhaseState state{{start.x, start.v}, Region::kDrivingContact};
      EventRecorder recorder;
      const double t0 = tau_star - back;
      ASSERT_EQ(propagator->Advance(0, t0, t0 + 3.0 * step, &state, &recorder, nullptr),
                RunOutcome::kCompleted);
      EXPECT_EQ(recorder.events.size(), 3u) << "eps " << eps << ", fraction " << fraction;
    }
  }
}

// phi_0 and phi_0 + 2 pi n are the same excitation; a huge phase must not turn into
// rounding noise in w t + phi_0.
TEST(ExactSolverReview, HugePhasesGiveTheSameOrbitAsTheirReducedValue) {
  LoadingSpec loading;
  loading.load_ratio = 0.5;
  loading.phase_rad = 1e16;
  const Model huge = ResolveModel(GearPairSpec{}, loading, DampingLaw::kNonlinear).model;
  loading.phase_rad = std::remainder(1e16, 2.0 * M_PI);
  const Model reduced = ResolveModel(GearPairSpec{}, loading, DampingLaw::kNonlinear).model;
  SteadyStateOptions options;
  options.keep_orbit_samples = false;
  const SteadyStateResult a = SolveSteadyState(huge, options);
  const SteadyStateResult b = SolveSteadyState(reduced, options);
  EXPECT_EQ(a.metrics.x_max_m, b.metrics.x_max_m);
  EXPECT_EQ(a.metrics.entries_driven, b.metrics.entries_driven);
}

// Just below critical damping the contact solution must stay finite (w_d was computed as
// sqrt(w_n^2 - sigma^2), which cancels to 0), or the input is rejected.
TEST(ExactSolverReview, NearCriticalDampingIsFiniteOrRejected) {
  for (double zeta : {0.999999, 1.0 - 1e-11, std::nextafter(1.0, 0.0)}) {
    GearPairSpec gear;
    gear.damping_ratio = zeta;
    LoadingSpec loading;
    loading.load_ratio = 0.5;
    try {
      const Model model = ResolveModel(gear, loading, DampingLaw::kNonlinear).model;
      SteadyStateOptions options;
      options.keep_orbit_samples = false;
      options.max_periods = 50;
      const SteadyStateResult r = SolveSteadyState(model, options);
      EXPECT_TRUE(std::isfinite(r.metrics.x_max_m)) << zeta;
      EXPECT_TRUE(std::isfinite(r.poincare_points.back().x_m)) << zeta;
    } catch (const InvalidInputError& error) {
      EXPECT_NE(std::string(error.what()).find("damping"), std::string::npos) << zeta;
    }
  }
}

// The same period-1 orbit watched over three periods has three times the envelope of
// one: the one-sided limits at switches pair up in every period, not only the first.
TEST(ExactSolverReview, AccelerationEnvelopeScalesWithTheNumberOfPeriodsObserved) {
  const Model model = testing::PaperModel(0.5, DampingLaw::kNonlinear);
  SteadyStateOptions options;
  options.keep_orbit_samples = false;
  options.compute_envelopes = true;
  const SteadyStateResult one = SolveSteadyState(model, options);
  ASSERT_TRUE(one.converged());
  const std::size_t per_period = one.metrics.a_envelope.size();
  internal::PhaseState state{one.poincare_points.back(),
                             internal::InitialRegion(model, one.poincare_points.back(),
                                                     model.phase_rad)};
  auto propagator = internal::MakeExactPropagator(model);
  internal::OrbitObserver observer(model, 3 * model.Period(), 48,
                                   {.keep_samples = false, .with_envelopes = true});
  for (int p = 0; p < 3; ++p) {
    ASSERT_EQ(propagator->Advance(p, 0.0, model.Period(), &state, &observer, nullptr),
              RunOutcome::kCompleted);
  }
  EXPECT_EQ(observer.Finish().a_envelope.size(), 3 * per_period);
}

}  // namespace
}  // namespace gearrattle::core
