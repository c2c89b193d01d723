// The exact solver against analytic truths of the model.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include "free_flight_motion.h"
#include "gearrattle/steady_state.h"
#include "propagator.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

using testing::PaperModel;

SteadyStateResult Steady(const Model& model, State initial = {}) {
  SteadyStateOptions options;
  options.keep_orbit_samples = false;
  options.initial_state = initial;
  return SolveSteadyState(model, options);
}

// The state at t = 0 of the linear forced response in driving contact.
State LinearOrbitStart(const Model& m) {
  const std::complex<double> z =
      m.force_amplitude_n / std::complex<double>(m.stiffness_n_per_m - m.mass_kg * m.omega_rad_s * m.omega_rad_s,
                                                 m.damping_n_s_per_m * m.omega_rad_s);
  const std::complex<double> p = z * std::polar(1.0, m.phase_rad);
  return {m.half_backlash_m + m.mean_force_n / m.stiffness_n_per_m + p.imag(),
          m.omega_rad_s * p.real()};
}

class NonImpactTest : public ::testing::TestWithParam<DampingLaw> {};

// alpha = 2: contact is never lost, so the response is the linear forced response about
// the static deflection: x = b + F_m / k + (F_p H(r) / k) sin(w t + phi_0 - psi).
// Near w_n / 2 an impacting attractor coexists with it (docs/model.md), so the run
// starts on the linear orbit: it must then be an orbit of the non-linear model too.
TEST_P(NonImpactTest, ResponseEqualsLinearForcedResponse) {
  for (double frequency_hz : {20.0, 500.0, 3000.0}) {
    const Model model = PaperModel(2.0, GetParam(), frequency_hz);
    const SteadyStateResult r = Steady(model, LinearOrbitStart(model));
    ASSERT_TRUE(r.converged());
    ASSERT_EQ(r.metrics.status, ImpactStatus::kNonImpact) << frequency_hz;
    const double k = model.stiffness_n_per_m;
    const double amplitude = model.force_amplitude_n * model.LinearAmplification() / k;
    const double centre = model.half_backlash_m + model.mean_force_n / k;
    // Extremes are located where v = 0, where x is flat: a time error dt moves x by
    // ~ a dt^2, far below rounding. What remains is the rounding of a sum of terms of
    // size ~1e-5 m: 1e-12 relative to the amplitude is hundreds of ulps of headroom.
    EXPECT_NEAR(0.5 * (r.metrics.x_max_m - r.metrics.x_min_m), amplitude, 1e-12 * amplitude);
    EXPECT_NEAR(0.5 * (r.metrics.x_max_m + r.metrics.x_min_m), centre, 1e-12 * amplitude);
    // The acceleration amplitude is w^2 times that of x.
    const double w2 = model.omega_rad_s * model.omega_rad_s;
    EXPECT_NEAR(r.metrics.a_max_m_s2, w2 * amplitude, 1e-9 * w2 * amplitude);
    EXPECT_EQ(r.metrics.entries_driving + r.metrics.entries_driven, 0);
    EXPECT_DOUBLE_EQ(r.metrics.fraction_driving_contact, 1.0);
  }
}

INSTANTIATE_TEST_SUITE_P(BothDampingLaws, NonImpactTest,
                         ::testing::Values(DampingLaw::kNonlinear, DampingLaw::kLinear),
                         [](const auto& param_info) { return std::string(ToString(param_info.param)); });

// In a non-impact orbit the damper always acts, so the two laws are the same equation.
TEST(DampingLaws, AgreeExactlyWhenContactIsNeverLost) {
  for (double alpha : {1.5, 2.0, 5.0}) {
    const SteadyStateResult gsnd = Steady(PaperModel(alpha, DampingLaw::kNonlinear));
    const SteadyStateResult gsld = Steady(PaperModel(alpha, DampingLaw::kLinear));
    ASSERT_EQ(gsnd.metrics.status, ImpactStatus::kNonImpact);
    // Same closed forms, same operations: bit for bit.
    EXPECT_EQ(gsnd.poincare_points.back().x_m, gsld.poincare_points.back().x_m);
    EXPECT_EQ(gsnd.poincare_points.back().v_m_s, gsld.poincare_points.back().v_m_s);
    EXPECT_EQ(gsnd.metrics.x_max_m, gsld.metrics.x_max_m);
    EXPECT_EQ(gsnd.metrics.a_min_m_s2, gsld.metrics.a_min_m_s2);
  }
}

TEST(DampingLaws, DifferWhenTeethSeparate) {
  for (double alpha : {0.5, 0.996}) {
    const SteadyStateResult gsnd = Steady(PaperModel(alpha, DampingLaw::kNonlinear));
    const SteadyStateResult gsld = Steady(PaperModel(alpha, DampingLaw::kLinear));
    ASSERT_NE(gsnd.metrics.status, ImpactStatus::kNonImpact);
    // The paper's findings (figs. 4-9): without damping in the backlash, GSND rattles
    // harder: larger DTE range, larger accelerations, more impacts, and a larger peak
    // damping force in contact.
    EXPECT_GT(gsnd.metrics.x_max_m - gsnd.metrics.x_min_m,
              gsld.metrics.x_max_m - gsld.metrics.x_min_m);
    EXPECT_GT(gsnd.metrics.a_max_m_s2 - gsnd.metrics.a_min_m_s2,
              gsld.metrics.a_max_m_s2 - gsld.metrics.a_min_m_s2);
    EXPECT_GT(gsnd.metrics.entries_driving + gsnd.metrics.entries_driven,
              gsld.metrics.entries_driving + gsld.metrics.entries_driven);
    EXPECT_GT(gsnd.metrics.peak_damping_force_n, gsld.metrics.peak_damping_force_n);
    EXPECT_GT(gsnd.metrics.fraction_free_flight, gsld.metrics.fraction_free_flight);
  }
}

// A model with no excitation at all, built directly (the public API requires F_p > 0).
Model UnforcedModel(DampingLaw law) {
  Model model = PaperModel(0.5, law);
  model.mean_force_n = 0.0;
  model.force_amplitude_n = 0.0;
  return model;
}

TEST(FreeFlight, WithoutForceIsUniformMotionUnderNonlinearDamping) {
  const Model model = UnforcedModel(DampingLaw::kNonlinear);
  const internal::FreeFlightMotion motion(model, 0.3, -1e-5, 0.25, /*tau0=*/0.0);
  for (double s : {0.0, 1e-9, 1e-6, 1e-4, 3e-3}) {
    const internal::Kinematics k = motion.At(s);
    // x = x0 + v0 s: one multiply-add in exact arithmetic; allow an ulp of the result.
    EXPECT_NEAR(k.x, -1e-5 + 0.25 * s, 2 * std::numeric_limits<double>::epsilon() * 1e-3);
    EXPECT_EQ(k.v, 0.25);
    EXPECT_EQ(k.a, 0.0);
  }
}

TEST(FreeFlight, WithoutForceDecaysExponentiallyUnderLinearDamping) {
  const Model model = UnforcedModel(DampingLaw::kLinear);
  const double gamma = model.damping_n_s_per_m / model.mass_kg;
  const internal::FreeFlightMotion motion(model, 0.0, 2e-5, -0.1, /*tau0=*/0.0);
  for (double s : {1e-8, 1e-5, 2e-4, 1e-3}) {
    const internal::Kinematics k = motion.At(s);
    const double decay = std::exp(-gamma * s);
    // Closed form v0 e^(-gamma s) and x0 + v0 (1 - e^(-gamma s)) / gamma: the phi
    // functions reproduce expm1 to a few ulps.
    EXPECT_NEAR(k.v, -0.1 * decay, 1e-15 * 0.1);
    EXPECT_NEAR(k.x, 2e-5 - 0.1 * (-std::expm1(-gamma * s)) / gamma, 1e-15 * 2e-5);
  }
}

// Free flight against direct quadrature of the forcing: x'' = F(t) / m (GSND).
TEST(FreeFlight, MatchesTaylorExpansionOfTheForcingForShortTimes) {
  const Model model = PaperModel(0.5, DampingLaw::kNonlinear);
  const double theta0 = 1.1;
  const internal::FreeFlightMotion motion(model, theta0, 0.0, 0.0, /*tau0=*/0.0);
  const double s = 1e-4;
  const double w = model.omega_rad_s;
  const double m = model.mass_kg;
  // x(s) = sum_n F^(n)(t0) s^(n+2) / ((n+2)! m); the series converges fast for w s << 1.
  double expected = 0.0;
  double factorial = 2.0;
  for (int n = 0; n < 12; ++n) {
    factorial *= (n == 0) ? 1.0 : (n + 2);
    const double derivative =
        (n == 0 ? model.mean_force_n : 0.0) +
        model.force_amplitude_n * std::pow(w, n) * std::sin(theta0 + n * M_PI / 2);
    expected += derivative * std::pow(s, n + 2) / (factorial * m);
  }
  // Both are accurate to rounding of ~1e-4 m quantities; 1e-14 relative is ~50 ulps.
  EXPECT_NEAR(motion.At(s).x, expected, 1e-14 * std::abs(expected));
}

class EventRecorder : public internal::PropagationObserver {
 public:
  void OnContactEvent(const ContactEvent& event) override { events.push_back(event); }
  std::vector<ContactEvent> events;
};

// One contact half-cycle without forcing: the mesh is a damped spring, so the teeth
// leave after pi / w_d with the velocity reversed and scaled by exp(-pi zeta / sqrt(1 -
// zeta^2)), the classical coefficient of restitution of a Kelvin-Voigt contact.
TEST(Contact, HalfCycleWithoutForceReturnsWithRestitutionVelocityRatio) {
  for (double zeta : {0.0, 0.05, 0.3}) {
    Model model = UnforcedModel(DampingLaw::kNonlinear);
    model.damping_n_s_per_m = 2.0 * zeta * std::sqrt(model.stiffness_n_per_m * model.mass_kg);
    auto propagator = internal::MakeExactPropagator(model);
    internal::PhaseState state{{model.half_backlash_m, 0.2}, Region::kDrivingContact};
    EventRecorder recorder;
    const double wn = model.NaturalFrequency();
    const double wd = wn * std::sqrt(1.0 - zeta * zeta);
    ASSERT_EQ(propagator->Advance(0, 0.0, 1.5 * M_PI / wd, &state, &recorder, nullptr),
              RunOutcome::kCompleted);
    ASSERT_GE(recorder.events.size(), 1u);
    const ContactEvent& leave = recorder.events.front();
    EXPECT_EQ(leave.transition, ContactTransition::kLeave);
    const double ratio = std::exp(-M_PI * zeta / std::sqrt(1.0 - zeta * zeta));
    // Closed form evaluated at a root located to a few ulps: the velocity is then
    // accurate to a few ulps too (1e-13 relative leaves a wide margin).
    EXPECT_NEAR(leave.v_m_s, -0.2 * ratio, 1e-13 * 0.2);
    EXPECT_NEAR(leave.t_s, M_PI / wd, 1e-13 * M_PI / wd);
    // Without forcing nothing brings it back: it flies freely after that.
    EXPECT_EQ(state.region, Region::kFreeFlight);
  }
}

}  // namespace
}  // namespace gearrattle::core
