// Engine-order excitation and loose-gear rattle (docs/rattle.md): the multi-harmonic
// forcing and the free-flight damping against a second solver, the paper's path kept bit
// for bit, the exact energy balance of the rattle metrics, the loose gear's mapping onto
// the paper's equation and its rigid-tooth rattle onset, and the trends the rattle
// literature reports.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "gearrattle/input_error.h"
#include "gearrattle/model.h"
#include "gearrattle/simulate.h"
#include "gearrattle/steady_state.h"

namespace gearrattle::core {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

SteadyStateResult Steady(const Model& model) {
  SteadyStateOptions options;
  options.keep_orbit_samples = false;
  return SolveSteadyState(model, options);
}

Model Resolve(const GearPairSpec& gear, const LoadingSpec& loading,
              DampingLaw law = DampingLaw::kNonlinear) {
  return ResolveModel(gear, loading, law).model;
}

// A loose gear on the default pinion at 800 rpm, firing order 2 (26.7 Hz), excited by
// one order-1 harmonic of `acceleration` rad/s^2 and held by `drag` N m.
LoadingSpec LooseGearLoading(double acceleration, double drag) {
  LoadingSpec loading;
  LooseGearSpec loose;
  loose.acceleration_harmonics = {{1, acceleration, 0.0}};
  loose.drag_torque_nm = drag;
  loading.loose_gear = loose;
  return loading;
}

// ---------------------------------------------------------------------------------
// The paper's path is unchanged.

TEST(MultiHarmonicForcing, AnOrderOneHarmonicIsThePapersAmplitudeBitForBit) {
  for (DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    LoadingSpec paper;
    paper.load_ratio = 0.5;
    paper.phase_rad = 0.3;
    LoadingSpec harmonic;
    harmonic.harmonics = {{1, 1200.0, 0.3}};  // F_p = F_m / alpha = 600 / 0.5
    const Model a = Resolve(GearPairSpec{}, paper, law);
    const Model b = Resolve(GearPairSpec{}, harmonic, law);
    ASSERT_TRUE(SameBits(a.force_amplitude_n, b.force_amplitude_n));
    ASSERT_TRUE(SameBits(a.phase_rad, b.phase_rad));
    const SteadyStateResult ra = Steady(a), rb = Steady(b);
    ASSERT_TRUE(ra.converged());
    EXPECT_TRUE(SameBits(ra.poincare_points.back().x_m, rb.poincare_points.back().x_m));
    EXPECT_TRUE(SameBits(ra.poincare_points.back().v_m_s, rb.poincare_points.back().v_m_s));
    EXPECT_TRUE(SameBits(ra.metrics.x_max_m, rb.metrics.x_max_m));
    EXPECT_TRUE(SameBits(ra.metrics.x_min_m, rb.metrics.x_min_m));
    EXPECT_TRUE(SameBits(ra.metrics.impact_energy_rate_w, rb.metrics.impact_energy_rate_w));
    EXPECT_EQ(ra.periods_to_converge, rb.periods_to_converge);
  }
}

TEST(MultiHarmonicForcing, AFreeFlightDampingEqualToTheLawsLeavesTheOrbitBitForBit) {
  // GSND's free flight is undamped and GSLD's is c_m: giving those values explicitly
  // must select the same closed forms, not a numerically different path.
  LoadingSpec loading;
  loading.load_ratio = 0.5;
  GearPairSpec undamped;
  undamped.free_flight_damping_n_s_per_m = 0.0;
  const SteadyStateResult gsnd = Steady(Resolve(GearPairSpec{}, loading));
  const SteadyStateResult gsnd_explicit = Steady(Resolve(undamped, loading));
  EXPECT_TRUE(SameBits(gsnd.poincare_points.back().x_m, gsnd_explicit.poincare_points.back().x_m));
  EXPECT_TRUE(SameBits(gsnd.metrics.x_min_m, gsnd_explicit.metrics.x_min_m));

  const Model linear = Resolve(GearPairSpec{}, loading, DampingLaw::kLinear);
  GearPairSpec damped;
  damped.free_flight_damping_n_s_per_m = linear.damping_n_s_per_m;
  const SteadyStateResult gsld = Steady(linear);
  const SteadyStateResult gsnd_as_gsld = Steady(Resolve(damped, loading));
  EXPECT_TRUE(SameBits(gsld.poincare_points.back().x_m, gsnd_as_gsld.poincare_points.back().x_m));
  EXPECT_TRUE(SameBits(gsld.metrics.x_min_m, gsnd_as_gsld.metrics.x_min_m));
}

// ---------------------------------------------------------------------------------
// Exact against CVODE.

// Both solvers from rest over 0.05 s (ten periods at 200 Hz, dozens of impacts), x
// compared on a 10 us grid. CVODE at rtol 1e-12 and atol 1e-16 m: its error in free
// flight, which is neutral in x and does not forget it (cvode_propagator_test), is set by
// atol_v = atol_x w_n; the loose gear's velocities are ~20x smaller than the paper
// pair's (0.02 against 0.4 m/s at impact), so at atol_x = 1e-15 m its CVODE run is off
// by 2e-6 b and converges onto the exact one as atol shrinks (6e-7 b at rtol 1e-10,
// 1.5e-8 b at 1e-12 with 1e-16 m). 1e-7 b is the bound. Measured when written:
// 1.8e-8 b (three harmonics), 1.3e-8 b (with c_f = 50 N s/m), 1.5e-8 b (loose gear).
constexpr double kSecondSolverTolerance_b = 1e-7;

double MaxDifferenceAgainstCvode(const Model& model, std::size_t* events) {
  SimulationOptions options;
  options.t_end_s = 0.05;
  options.sample_dt_s = 1e-5;
  CollectingSink exact, cvode;
  Simulate(model, options, &exact);
  SimulationOptions tight = options;
  tight.solver.kind = SolverKind::kCvode;
  tight.solver.cvode.relative_tolerance = 1e-12;
  tight.solver.cvode.absolute_tolerance_m = 1e-16;
  Simulate(model, tight, &cvode);
  EXPECT_EQ(exact.events.size(), cvode.events.size());
  *events = exact.events.size();
  double worst = 0.0;
  const std::size_t n = std::min(exact.samples.size(), cvode.samples.size());
  EXPECT_EQ(exact.samples.size(), cvode.samples.size());
  for (std::size_t i = 0; i < n; ++i) {
    worst = std::max(worst, std::abs(exact.samples.x_m[i] - cvode.samples.x_m[i]));
  }
  return worst / model.half_backlash_m;
}

TEST(MultiHarmonicForcing, ExactSolverAgreesWithCvodeUnderThreeHarmonics) {
  LoadingSpec loading;
  loading.load_ratio = 0.5;
  loading.frequency_hz = 200.0;
  loading.harmonics = {{2, 500.0, 0.3}, {3, 300.0, -1.0}};
  std::size_t events = 0;
  const double difference = MaxDifferenceAgainstCvode(Resolve(GearPairSpec{}, loading), &events);
  EXPECT_GT(events, 10u);  // the comparison crosses many switches
  EXPECT_LE(difference, kSecondSolverTolerance_b);
  std::printf("[ measured ] three harmonics: %zu events, max |dx| = %.2e b\n", events, difference);
}

TEST(MultiHarmonicForcing, ExactSolverAgreesWithCvodeWithFreeFlightDamping) {
  LoadingSpec loading;
  loading.load_ratio = 0.5;
  loading.frequency_hz = 200.0;
  loading.harmonics = {{2, 500.0, 0.3}, {3, 300.0, -1.0}};
  GearPairSpec gear;
  gear.free_flight_damping_n_s_per_m = 50.0;
  std::size_t events = 0;
  const double difference = MaxDifferenceAgainstCvode(Resolve(gear, loading), &events);
  EXPECT_GT(events, 10u);
  EXPECT_LE(difference, kSecondSolverTolerance_b);
  std::printf("[ measured ] c_f = 50 N s/m: %zu events, max |dx| = %.2e b\n", events, difference);
}

TEST(MultiHarmonicForcing, ExactSolverAgreesWithCvodeOnALooseGear) {
  LoadingSpec loading = LooseGearLoading(800.0, 0.05);
  loading.loose_gear->acceleration_harmonics.push_back({2, 250.0, 0.6});
  loading.loose_gear->viscous_drag_nm_s = 2e-4;
  std::size_t events = 0;
  const double difference = MaxDifferenceAgainstCvode(Resolve(GearPairSpec{}, loading), &events);
  EXPECT_GT(events, 2u);
  EXPECT_LE(difference, kSecondSolverTolerance_b);
  std::printf("[ measured ] loose gear: %zu events, max |dx| = %.2e b\n", events, difference);
}

// ---------------------------------------------------------------------------------
// Energy balance.

// Over a periodic orbit the spring is conservative and x returns, so the mean power of
// the forcing equals the mean power of the damping. Both are exact integrals (closed
// forms per arc; an 8-point Gauss-Legendre rule, far below round-off, on damped free
// flight), so the balance holds to the round-off of summing them over the arcs. That
// round-off scales with the work the forcing does in and out over a period, ~ max|F|
// (x_max - x_min) / T, not with the net power: a loose gear held on its flank has a net
// power of 1e-10 W out of a work scale of 1e-3 W. So the residual is measured against
// that scale; a held gear's x' is itself a small difference of closed-form terms, some
// hundred ulps off, so 1e-11 is allowed. Measured with the closed forms (issue 23): 0 to
// 1.5e-16 of the scale on the impacting orbits, 2.9e-16 of the scale (6.3e-13 of the
// dissipated power) on the held gear; with the Gauss rule on every arc before, up to
// 8.4e-13 of the scale.
constexpr double kEnergyBalanceOfWorkScale = 1e-11;

struct BalanceCase {
  std::string name;
  GearPairSpec gear;
  LoadingSpec loading;
  DampingLaw law = DampingLaw::kNonlinear;
};

TEST(RattleMetrics, InputPowerEqualsDissipatedPowerOnEveryPeriodicOrbit) {
  std::vector<BalanceCase> cases;
  {
    BalanceCase c{"paper GSND alpha 0.5", {}, {}};
    c.loading.load_ratio = 0.5;
    cases.push_back(c);
    c.name = "paper GSLD alpha 0.5";
    c.law = DampingLaw::kLinear;
    cases.push_back(c);
  }
  {
    BalanceCase c{"three harmonics at 200 Hz", {}, {}};
    c.loading.load_ratio = 0.5;
    c.loading.frequency_hz = 200.0;
    c.loading.harmonics = {{2, 300.0, 0.5}, {3, 100.0, 1.0}};
    cases.push_back(c);
    c.name = "three harmonics, c_f = 50 N s/m";
    c.gear.free_flight_damping_n_s_per_m = 50.0;
    cases.push_back(c);
  }
  {
    BalanceCase c{"loose gear, rattling", {}, LooseGearLoading(800.0, 0.05)};
    c.gear.damping_ratio = 0.2;
    cases.push_back(c);
    c.name = "loose gear, held (non-impact)";
    c.loading = LooseGearLoading(100.0, 0.05);
    cases.push_back(c);
  }
  for (const BalanceCase& c : cases) {
    SCOPED_TRACE(c.name);
    const SteadyStateResult r = Steady(Resolve(c.gear, c.loading, c.law));
    ASSERT_TRUE(r.converged()) << r.BriefReport();
    const OrbitMetrics& m = r.metrics;
    ASSERT_GT(m.dissipated_power_w, 0.0);
    const Model model = Resolve(c.gear, c.loading, c.law);
    double largest_force = std::abs(model.mean_force_n) + model.force_amplitude_n;
    for (const ForceHarmonic& h : model.harmonics) largest_force += std::abs(h.amplitude_n);
    const double work_scale = largest_force * (m.x_max_m - m.x_min_m) / m.duration_s;
    const double residual = std::abs(m.input_power_w - m.dissipated_power_w);
    EXPECT_LE(residual, kEnergyBalanceOfWorkScale * work_scale);
    std::printf("[ measured ] %-34s %-20s P_in %.6e W  residual %.1e of P_diss, %.1e of scale\n",
                c.name.c_str(), std::string(ToString(m.status)).c_str(), m.input_power_w,
                residual / m.dissipated_power_w, residual / work_scale);
  }
}

TEST(RattleMetrics, ImpactRatesVelocitiesAndEnergyFollowFromTheContactEntries) {
  LoadingSpec loading;
  loading.load_ratio = 0.5;
  const SteadyStateResult r = Steady(Resolve(GearPairSpec{}, loading));
  ASSERT_TRUE(r.converged());
  const OrbitMetrics& m = r.metrics;
  const Model model = Resolve(GearPairSpec{}, loading);
  EXPECT_DOUBLE_EQ(m.impact_rate_driving_hz, m.entries_driving / m.duration_s);
  EXPECT_DOUBLE_EQ(m.impact_rate_driven_hz, m.entries_driven / m.duration_s);
  double sum_v2 = 0.0, largest = 0.0;
  int n = 0;
  for (const auto* list : {&m.impact_velocities_driving_m_s, &m.impact_velocities_driven_m_s}) {
    for (double v : *list) {
      sum_v2 += v * v;
      largest = std::max(largest, std::abs(v));
      ++n;
    }
  }
  ASSERT_GT(n, 0);
  EXPECT_DOUBLE_EQ(m.impact_velocity_rms_m_s, std::sqrt(sum_v2 / n));
  EXPECT_DOUBLE_EQ(m.impact_velocity_max_m_s, largest);
  EXPECT_DOUBLE_EQ(m.impact_energy_rate_w, 0.5 * model.mass_kg * sum_v2 / m.duration_s);
  EXPECT_DOUBLE_EQ(m.rattle_index, RattleIndex(m.impact_energy_rate_w));
  EXPECT_DOUBLE_EQ(RattleIndex(1e-12), 10.0 * std::log10(2.0));  // P = reference: 3 dB
  EXPECT_EQ(RattleIndex(0.0), 0.0);
}

// ---------------------------------------------------------------------------------
// The loose gear.

TEST(LooseGear, ResolvesToTheEquivalentMassMeanForceAndHarmonics) {
  GearPairSpec gear;
  LoadingSpec loading = LooseGearLoading(600.0, 0.08);
  loading.loose_gear->acceleration_harmonics.push_back({3, 90.0, 0.4});
  loading.loose_gear->excitation_scale = 1.5;
  loading.loose_gear->shaft_speed_rpm = 900.0;
  loading.loose_gear->firing_order = 2.0;
  const ResolvedModel resolved = ResolveModel(gear, loading, DampingLaw::kNonlinear);
  const Model& m = resolved.model;
  const double rp = resolved.pinion_base_radius_m, rg = resolved.gear_base_radius_m;
  const double mass = gear.gear_inertia_kg_m2 / (rg * rg);
  // Round-off of a few operations on each side.
  EXPECT_NEAR(m.mass_kg, mass, 1e-14 * mass);
  EXPECT_NEAR(m.mean_force_n, 0.08 / rg, 1e-14 * m.mean_force_n);
  EXPECT_NEAR(m.force_amplitude_n, mass * rp * 600.0 * 1.5, 1e-13 * m.force_amplitude_n);
  EXPECT_NEAR(m.omega_rad_s, 2.0 * M_PI * 2.0 * 900.0 / 60.0, 1e-13 * m.omega_rad_s);
  ASSERT_EQ(m.harmonics.size(), 1u);
  EXPECT_EQ(m.harmonics[0].order, 3);
  EXPECT_NEAR(m.harmonics[0].amplitude_n, mass * rp * 90.0 * 1.5, 1e-13 * m.harmonics[0].amplitude_n);
  EXPECT_DOUBLE_EQ(m.harmonics[0].phase_rad, 0.4);
}

TEST(LooseGear, ViscousDragAddsToTheMeanForceAndToTheDampingInBothRegions) {
  GearPairSpec gear;
  LoadingSpec dry = LooseGearLoading(600.0, 0.08);
  LoadingSpec wet = dry;
  wet.loose_gear->viscous_drag_nm_s = 3e-4;
  const ResolvedModel a = ResolveModel(gear, dry, DampingLaw::kNonlinear);
  const ResolvedModel b = ResolveModel(gear, wet, DampingLaw::kNonlinear);
  const double rp = a.pinion_base_radius_m, rg = a.gear_base_radius_m;
  const double gear_speed = 800.0 * 2.0 * M_PI / 60.0 * rp / rg;  // rad/s
  EXPECT_NEAR(b.model.mean_force_n - a.model.mean_force_n, 3e-4 * gear_speed / rg, 1e-12);
  const double cd = 3e-4 / (rg * rg);
  EXPECT_NEAR(b.model.DampingIn(Region::kFreeFlight), cd, 1e-12 * cd);
  EXPECT_NEAR(b.model.DampingIn(Region::kDrivingContact) - a.model.DampingIn(Region::kDrivingContact),
              cd, 1e-9 * cd);
}

TEST(LooseGear, RejectsAnExcitationWithoutAnOrderOneHarmonicNamingTheField) {
  LoadingSpec loading = LooseGearLoading(600.0, 0.08);
  loading.loose_gear->acceleration_harmonics = {{2, 100.0, 0.0}};
  try {
    ResolveModel(GearPairSpec{}, loading, DampingLaw::kNonlinear);
    FAIL() << "accepted a loose gear without an order-1 harmonic";
  } catch (const InvalidInputError& error) {
    ASSERT_FALSE(error.violations().empty());
    EXPECT_EQ(error.violations()[0].field, "model.loading.loose_gear.acceleration_harmonics");
  }
}

TEST(MultiHarmonicForcing, RejectsRepeatedOrdersAndAnOrderOneBesideALoadRatio) {
  LoadingSpec repeated;
  repeated.load_ratio = 0.5;
  repeated.harmonics = {{2, 100.0, 0.0}, {2, 50.0, 1.0}};
  LoadingSpec both;
  both.load_ratio = 0.5;
  both.harmonics = {{1, 100.0, 0.0}};
  for (const auto& [loading, field] :
       {std::pair{repeated, std::string("model.loading.harmonics[1].order")},
        std::pair{both, std::string("model.loading.harmonics[0].order")}}) {
    try {
      ResolveModel(GearPairSpec{}, loading, DampingLaw::kNonlinear);
      ADD_FAILURE() << "accepted " << field;
    } catch (const InvalidInputError& error) {
      ASSERT_FALSE(error.violations().empty());
      EXPECT_EQ(error.violations()[0].field, field);
    }
  }
}

// The smallest acceleration amplitude at which the steady orbit leaves contact, by
// bisection over the steady state's status (to 1e-6 relative).
double OnsetAcceleration(GearPairSpec gear, double drag, double low, double high) {
  for (int i = 0; i < 40 && high - low > 1e-6 * high; ++i) {
    const double mid = 0.5 * (low + high);
    const SteadyStateResult r = Steady(Resolve(gear, LooseGearLoading(mid, drag)));
    const bool separates = r.metrics.status != ImpactStatus::kNonImpact;
    (separates ? high : low) = mid;
  }
  return 0.5 * (low + high);
}

TEST(LooseGear, RattleOnsetTendsToTheRigidToothBalanceAsTheMeshStiffens) {
  // Rigid teeth: the gear stays on its flank while the inertia torque the pinion's
  // acceleration asks of it, J_g (R_p / R_g) A, is below the drag torque. With a mesh
  // spring the contact force of the non-impact orbit is F_m + F_p H(r) sin(.), so the
  // onset is A* = A_rigid / H(r), H -> 1 as w / w_n -> 0 (model.h LinearAmplification).
  const double drag = 0.05;
  double previous_gap = 1.0;
  for (double k : {2e6, 2e7, 2e8}) {
    SCOPED_TRACE(k);
    GearPairSpec gear;
    gear.mesh_stiffness_n_per_m = k;
    const ResolvedModel probe = ResolveModel(gear, LooseGearLoading(1.0, drag), DampingLaw::kNonlinear);
    const double rp = probe.pinion_base_radius_m, rg = probe.gear_base_radius_m;
    const double rigid = drag / (gear.gear_inertia_kg_m2 * rp / rg);
    const double onset = OnsetAcceleration(gear, drag, 0.2 * rigid, 2.0 * rigid);
    const double linear = rigid / probe.model.LinearAmplification();
    // The bisection's 1e-6 and the steady state's contact test (x against b to the
    // solver's tolerance) bound the agreement with linear theory.
    EXPECT_NEAR(onset / linear, 1.0, 1e-5);
    const double gap = std::abs(onset / rigid - 1.0);
    EXPECT_LT(gap, previous_gap);  // closer to the rigid balance as k grows
    previous_gap = gap;
    std::printf("[ measured ] k = %.0e N/m: onset %.6g rad/s^2, rigid %.6g, A*/A_rigid - 1 = %.2e\n",
                k, onset, rigid, onset / rigid - 1.0);
  }
  EXPECT_LT(previous_gap, 1e-3);  // at 2e8 N/m, w / w_n ~ 0.01
}

// ---------------------------------------------------------------------------------
// Trends against the literature.

TEST(LooseGear, RattleGrowsWithTheFluctuationAndFallsWithTheDrag) {
  // The qualitative picture of idle-rattle studies and of the inertia/drag balance that
  // tools such as DRIVA use: no rattle below the onset, a sharp rise at it, a level that
  // grows with the fluctuation and falls as the drag grows. Checked as monotone trends
  // over a coarse grid; no published figure was compared number by number (none was
  // available to us, docs/rattle.md).
  GearPairSpec gear;
  gear.damping_ratio = 0.2;  // periodic orbits at every point of the grid
  const double drag = 0.05;
  double previous = -1.0;
  // The onset of this gear at 0.05 N m is 564 rad/s^2 (the rigid-tooth test above).
  for (double a : {100.0, 800.0, 1200.0, 1600.0}) {
    const SteadyStateResult r = Steady(Resolve(gear, LooseGearLoading(a, drag)));
    ASSERT_TRUE(r.converged()) << a;
    if (a == 100.0) EXPECT_EQ(r.metrics.rattle_index, 0.0);  // below the onset: held
    EXPECT_GT(r.metrics.rattle_index, previous) << a;
    previous = r.metrics.rattle_index;
  }
  previous = 1e9;
  for (double t : {0.01, 0.02, 0.035, 0.05}) {  // all below 800 rad/s^2's onset drag
    const SteadyStateResult r = Steady(Resolve(gear, LooseGearLoading(800.0, t)));
    ASSERT_TRUE(r.converged()) << t;
    EXPECT_LT(r.metrics.impact_energy_rate_w, previous) << t;
    previous = r.metrics.impact_energy_rate_w;
  }
}

}  // namespace
}  // namespace gearrattle::core
