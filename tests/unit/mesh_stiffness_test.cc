// Time-varying mesh stiffness and static transmission error (docs/mesh-stiffness.md),
// against independent truth: Meissner's closed-form monodromy (Eigen's matrix
// exponential, not our arcs' closed forms), the constant-stiffness model it reduces
// to, CVODE on the same model, the linear response to the transmission error, the
// parametric-resonance tongues near f_m = 2 f_n / j, and a textbook contact ratio.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <numbers>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "gearrattle/input_error.h"
#include "gearrattle/model.h"
#include "gearrattle/periodic_orbit.h"
#include "gearrattle/steady_state.h"
#include "mesh_cycle.h"

namespace gearrattle::core {
namespace {

constexpr double kPi = std::numbers::pi;

// The paper's gear pair with a rectangular wave of +-20 % about k_m = 1e8 N/m
// (K1 0.8e8, K2 1.2e8 N/m over a contact ratio of 1.6: k_mean = 1.04e8 N/m), the
// forcing at `forcing_hz` and the mesh at `mesh_hz`.
struct MeshCase {
  double forcing_hz = 3000.0;
  double mesh_hz = 3000.0;
  double load_ratio = 5.0;  // far above the non-impact threshold at these frequencies
  double k1 = 0.8e8, k2 = 1.2e8, contact_ratio = 1.6, mesh_phase = 0.0;
  std::vector<HarmonicSpec> errors;
  DampingLaw law = DampingLaw::kNonlinear;
  double damping_ratio = 0.05;
};

ResolvedModel Resolve(const MeshCase& c) {
  GearPairSpec gear;
  gear.damping_ratio = c.damping_ratio;
  MeshCycleSpec mesh;
  mesh.mesh_frequency_hz = c.mesh_hz;
  mesh.single_tooth_stiffness_n_per_m = c.k1;
  mesh.double_tooth_stiffness_n_per_m = c.k2;
  mesh.contact_ratio = c.contact_ratio;
  mesh.mesh_phase_rad = c.mesh_phase;
  mesh.transmission_error_harmonics = c.errors;
  gear.mesh_cycle = mesh;
  LoadingSpec loading;
  loading.load_ratio = c.load_ratio;
  loading.frequency_hz = c.forcing_hz;
  return ResolveModel(gear, loading, c.law);
}

SteadyStateResult Solve(const Model& model, SolverKind kind = SolverKind::kExact) {
  SteadyStateOptions options;
  options.solver.kind = kind;
  if (kind == SolverKind::kCvode) {
    // Tight enough that CVODE's own error sits far below the 1e-7 b compared.
    options.solver.cvode.relative_tolerance = 1e-12;
    options.solver.cvode.absolute_tolerance_m = 1e-16;
  }
  options.samples_per_period = 512;
  return SolveSteadyState(model, options);
}

// Meissner's monodromy over one mesh cycle starting at the cycle's start (two pairs
// first): exp(A_1 t_1) exp(A_2 t_2), A_i = [[0, 1], [-K_i/m, -c/m]].
Eigen::Matrix2d MeissnerMonodromy(const Model& m) {
  const MeshStiffnessWave& w = *m.mesh;
  const double cycle = m.Period() / w.mesh_cycles;
  // In the balanced state (x, v / w_n), a similarity that leaves the eigenvalues alone:
  // raw entries 1 and k / m = 1e9 s^-2 cost the scaling-and-squaring exponential digits.
  const double wn = m.NaturalFrequency();
  auto a = [&](double k) {
    Eigen::Matrix2d matrix;
    matrix << 0.0, wn, -k / (m.mass_kg * wn), -m.damping_n_s_per_m / m.mass_kg;
    return matrix;
  };
  const Eigen::Matrix2d two = (a(w.double_pair_n_per_m) * ((w.contact_ratio - 1.0) * cycle)).exp();
  const Eigen::Matrix2d one = (a(w.single_pair_n_per_m) * ((2.0 - w.contact_ratio) * cycle)).exp();
  return one * two;
}

std::vector<std::complex<double>> SortedEigenvalues(const Eigen::Matrix2d& m) {
  Eigen::EigenSolver<Eigen::Matrix2d> solver(m);
  std::vector<std::complex<double>> values = {solver.eigenvalues()[0], solver.eigenvalues()[1]};
  std::sort(values.begin(), values.end(), [](auto x, auto y) {
    return std::abs(x) != std::abs(y) ? std::abs(x) > std::abs(y) : x.imag() > y.imag();
  });
  return values;
}

TEST(MeshStiffness, NonImpactOrbitHasMeissnersMultipliers) {
  // Forcing at the mesh frequency, below, between and above the tongues (f_n = 5.6 kHz
  // at k_mean, so 2 f_n = 11.2 kHz), away from where a harmonic of the wave meets f_n
  // (there the response to F_m through the varying stiffness loses contact).
  for (const double hz : {500.0, 1500.0, 8000.0, 20000.0}) {
    for (const double phase : {0.0, 2.0}) {
      MeshCase c;
      c.forcing_hz = c.mesh_hz = hz;
      c.mesh_phase = phase;
      const Model model = Resolve(c).model;
      ASSERT_TRUE(model.mesh.has_value());
      ASSERT_EQ(model.mesh->mesh_cycles, 1);
      ASSERT_EQ(model.forcing_cycles, 1);
      const SteadyStateResult r = Solve(model);
      ASSERT_TRUE(r.converged()) << hz << " Hz: " << r.BriefReport();
      ASSERT_EQ(r.metrics.status, ImpactStatus::kNonImpact) << hz << " Hz";
      ASSERT_TRUE(r.floquet.computed);
      // The monodromy from any start in the cycle is similar to the one from its start,
      // so the eigenvalues do not depend on the mesh phase.
      const auto expected = SortedEigenvalues(MeissnerMonodromy(model));
      for (int i = 0; i < 2; ++i) {
        const FloquetMultiplier& mu = r.floquet.multipliers[i];
        // Round-off of two closed-form 2x2 products against Eigen's Pade exponential:
        // a few ulps of |mu| (measured below 1e-15 relative when written).
        EXPECT_NEAR(mu.log_modulus, std::log(std::abs(expected[i])), 1e-12) << hz << " Hz, " << i;
        const double scale = std::abs(expected[0]);
        EXPECT_NEAR(mu.re, expected[i].real(), 1e-12 * scale) << hz << " Hz, " << i;
        EXPECT_NEAR(std::abs(mu.im), std::abs(expected[i].imag()), 1e-12 * scale) << hz << " Hz";
      }
      // det = exp(-(c/m) T_m): the trace of both A_i is -c/m.
      const double log_det = -(model.damping_n_s_per_m / model.mass_kg) * model.Period();
      EXPECT_NEAR(r.floquet.log_determinant, log_det, 1e-12 * std::abs(log_det)) << hz << " Hz";
    }
  }
}

TEST(MeshStiffness, EqualStiffnessLevelsAreTheConstantStiffnessModelBitForBit) {
  MeshCase c;
  c.forcing_hz = 1000.0;
  c.mesh_hz = 2345.678;  // not even commensurate: nothing varies at the mesh frequency
  c.load_ratio = 0.5;
  c.k1 = c.k2 = 1e8;
  const Model with_cycle = Resolve(c).model;
  LoadingSpec loading;
  loading.load_ratio = 0.5;
  loading.frequency_hz = 1000.0;
  const Model constant = ResolveModel(GearPairSpec{}, loading, DampingLaw::kNonlinear).model;
  EXPECT_FALSE(with_cycle.mesh.has_value());
  EXPECT_EQ(with_cycle.forcing_cycles, 1);
  EXPECT_EQ(with_cycle.stiffness_n_per_m, constant.stiffness_n_per_m);
  EXPECT_EQ(with_cycle.damping_n_s_per_m, constant.damping_n_s_per_m);
  const SteadyStateResult a = Solve(with_cycle), b = Solve(constant);
  ASSERT_TRUE(a.converged() && b.converged());
  EXPECT_EQ(a.poincare_points.back().x_m, b.poincare_points.back().x_m);
  EXPECT_EQ(a.poincare_points.back().v_m_s, b.poincare_points.back().v_m_s);
  EXPECT_EQ(a.metrics.x_max_m, b.metrics.x_max_m);
  EXPECT_EQ(a.metrics.x_min_m, b.metrics.x_min_m);
}

// The same with the wave kept (a direct model): the scheduled switches cut the contact
// arcs and restart the closed form, which may move the result by round-off only.
TEST(MeshStiffness, ScheduledSwitchesBetweenEqualLevelsMoveNothingButRoundOff) {
  LoadingSpec loading;
  loading.load_ratio = 0.5;
  loading.frequency_hz = 1000.0;
  const Model constant = ResolveModel(GearPairSpec{}, loading, DampingLaw::kNonlinear).model;
  Model waved = constant;
  waved.mesh = MeshStiffnessWave{3, 1e8, 1e8, 1.6, 0.3, 0.0, 0};
  const SteadyStateResult a = Solve(waved), b = Solve(constant);
  ASSERT_TRUE(a.converged() && b.converged()) << a.BriefReport();
  ASSERT_EQ(a.orbit.size(), b.orbit.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < a.orbit.size(); ++i) {
    worst = std::max(worst, std::abs(a.orbit.x_m[i] - b.orbit.x_m[i]));
  }
  // Restarting the closed forms at a switch costs a few ulps of the state; an impacting
  // orbit amplifies that by at most its sensitivity over a period (1e3 here).
  EXPECT_LT(worst / constant.half_backlash_m, 1e-11);
  EXPECT_EQ(a.metrics.entries_driving, b.metrics.entries_driving);
  EXPECT_EQ(a.metrics.entries_driven, b.metrics.entries_driven);
}

// Over the orbit's samples; a period-k orbit may be entered at any of its k strobe
// points, so the second orbit is compared at the cyclic shift (by whole periods) that
// fits best.
double MaxDeviationOverB(const SteadyStateResult& a, const SteadyStateResult& b, double half_backlash) {
  EXPECT_EQ(a.orbit.size(), b.orbit.size());
  const std::size_t n = std::min(a.orbit.size(), b.orbit.size()) - 1;  // the last is the first
  const int k = std::max(1, a.multiplicity);
  double best = std::numeric_limits<double>::infinity();
  for (int shift = 0; shift < k; ++shift) {
    double worst = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = (i + shift * n / k) % n;
      worst = std::max(worst, std::abs(a.orbit.x_m[i] - b.orbit.x_m[j]));
    }
    best = std::min(best, worst);
  }
  return best / half_backlash;
}

TEST(MeshStiffness, ExactSolverMatchesCvodeWithTheRectangularWaveAndTransmissionError) {
  struct Variant {
    double forcing_hz, mesh_hz, load_ratio;
    std::vector<HarmonicSpec> errors;
    DampingLaw law;
  };
  // Impacting orbits that settle within a hundred periods (many others do not: the wave
  // makes long transients, period 8 and chaos common at these loads).
  const Variant variants[] = {
      {2000.0, 4000.0, 0.5, {}, DampingLaw::kNonlinear},   // driven-side impacts, period 1
      {500.0, 1500.0, 0.5, {}, DampingLaw::kNonlinear},    // a period-2 orbit
      // common periods of two forcing and five mesh cycles, with STE
      {3000.0, 7500.0, 0.5, {{1, 1e-6, 0.4}}, DampingLaw::kNonlinear},
      {1000.0, 2500.0, 0.5, {{1, 2e-6, 0.4}}, DampingLaw::kLinear},
  };
  for (const Variant& v : variants) {
    MeshCase c;
    c.forcing_hz = v.forcing_hz;
    c.mesh_hz = v.mesh_hz;
    c.load_ratio = v.load_ratio;
    c.errors = v.errors;
    c.law = v.law;
    const Model model = Resolve(c).model;
    const SteadyStateResult exact = Solve(model);
    const SteadyStateResult cvode = Solve(model, SolverKind::kCvode);
    ASSERT_TRUE(exact.converged()) << exact.BriefReport();
    ASSERT_TRUE(cvode.converged()) << cvode.BriefReport();
    ASSERT_NE(exact.metrics.status, ImpactStatus::kNonImpact);
    EXPECT_EQ(exact.multiplicity, cvode.multiplicity);
    EXPECT_EQ(exact.metrics.status, cvode.metrics.status);
    // The goal: CVODE at rtol 1e-12 agrees with the exact solution to 1e-7 b.
    const double deviation = MaxDeviationOverB(exact, cvode, model.half_backlash_m);
    EXPECT_LT(deviation, 1e-7) << v.forcing_hz << " / " << v.mesh_hz << " Hz";
    std::printf("exact vs CVODE, %g / %g Hz, %zu STE harmonics: %.2e b\n", v.forcing_hz,
                v.mesh_hz, v.errors.size(), deviation);
  }
}

TEST(MeshStiffness, SmoothFourierWaveApproachesTheRectangularOneUnderCvode) {
  MeshCase c;
  c.forcing_hz = 2000.0;
  c.mesh_hz = 4000.0;
  c.load_ratio = 0.5;
  const Model rectangular = Resolve(c).model;
  Model smooth = rectangular;
  smooth.mesh->fourier_terms = 64;
  const SteadyStateResult a = Solve(rectangular);
  SteadyStateOptions options;
  options.solver.kind = SolverKind::kCvode;  // at its default tolerances
  options.samples_per_period = 512;
  const SteadyStateResult b = SolveSteadyState(smooth, options);
  ASSERT_TRUE(a.converged() && b.converged()) << b.BriefReport();
  // The truncated series differs from the wave by O(1) near the jumps only (Gibbs), over
  // a fraction ~1 / n of the cycle: the motion, which integrates the spring force twice,
  // moves by far less than b (measured 1.9e-5 b at n = 64). A wrong phase or sign of the
  // series moves it by tenths of b.
  const double deviation = MaxDeviationOverB(a, b, rectangular.half_backlash_m);
  EXPECT_LT(deviation, 1e-3);
  std::printf("rectangular (exact) vs 64-term Fourier (CVODE): %.2e b\n", deviation);
  EXPECT_THROW(Solve(smooth), InvalidInputError);  // no closed form for the exact solver
}

// K1 = K2 with a transmission error: the linear oscillator forced by F_m, F_p and
// m (j w_m)^2 E_j on the relative displacement x - e. Its periodic response is the sum
// of the three phasor responses; with f_m = 1.5 f the common period is two forcing
// periods.
TEST(MeshStiffness, TransmissionErrorDrivesTheRelativeDisplacementLinearly) {
  MeshCase c;
  c.forcing_hz = 800.0;
  c.mesh_hz = 1200.0;
  c.k1 = c.k2 = 1e8;
  c.errors = {{1, 1e-6, 0.7}};
  const Model model = Resolve(c).model;
  ASSERT_EQ(model.forcing_cycles, 2);
  const SteadyStateResult r = Solve(model);
  ASSERT_TRUE(r.converged()) << r.BriefReport();
  ASSERT_EQ(r.metrics.status, ImpactStatus::kNonImpact);
  const double m = model.mass_kg, k = model.stiffness_n_per_m, cm = model.damping_n_s_per_m;
  auto response = [&](double amplitude, double w, double phase, double t) {
    const std::complex<double> z = amplitude / std::complex<double>(k - m * w * w, cm * w);
    return std::imag(z * std::exp(std::complex<double>(0.0, w * t + phase)));
  };
  const double w = 2.0 * kPi * c.forcing_hz, wm = 2.0 * kPi * c.mesh_hz;
  const double t0 = r.periods_to_converge * model.Period();
  double worst = 0.0;
  for (std::size_t i = 0; i < r.orbit.size(); ++i) {
    const double t = t0 + r.orbit.t_s[i];
    const double expected = model.half_backlash_m + model.mean_force_n / k +
                            response(model.force_amplitude_n, w, model.phase_rad, t) +
                            response(m * wm * wm * 1e-6, wm, 0.7, t);
    worst = std::max(worst, std::abs(r.orbit.x_m[i] - expected));
  }
  // The transient has decayed to far below this after convergence (1e-13 m repetition).
  EXPECT_LT(worst / model.half_backlash_m, 1e-8);
}

// The multipliers of the non-impact orbit at f_m (forcing at f_m, so that the orbit
// has the mesh period). Shooting finds the orbit whether it is stable or not.
FloquetAnalysis NonImpactMultipliers(double mesh_hz, double damping_ratio) {
  MeshCase c;
  c.forcing_hz = c.mesh_hz = mesh_hz;
  c.load_ratio = 50.0;  // a small F_p: what remains is the response to F_m through k(t)
  c.damping_ratio = damping_ratio;
  const Model model = Resolve(c).model;
  ShootingOptions options;
  options.guess = {model.half_backlash_m + model.mean_force_n / model.stiffness_n_per_m, 0.0};
  options.keep_orbit_samples = false;
  options.samples_per_period = 64;
  const SteadyStateResult r = FindPeriodicOrbit(model, options);
  EXPECT_TRUE(r.converged()) << mesh_hz << " Hz: " << r.BriefReport();
  EXPECT_EQ(r.metrics.status, ImpactStatus::kNonImpact) << mesh_hz << " Hz";
  return r.floquet;
}

// Inside a tongue of Meissner's equation the multipliers are real, outside a complex
// pair: with constant damping, x = e^(-c t / 2m) y turns it into the undamped Hill
// equation for y, so |mu_1| / sqrt(det) is 1 outside a tongue and above 1 inside, for any
// damping; the orbit is unstable where |mu_1| itself exceeds 1.
double TongueIndicator(const FloquetAnalysis& f) {
  return std::exp(f.multipliers[0].log_modulus - 0.5 * f.log_determinant);
}

TEST(MeshStiffness, InstabilityTonguesSitNearTwiceTheNaturalFrequencyOverJ) {
  const double fn = Resolve(MeshCase{}).model.NaturalFrequency() / (2.0 * kPi);
  // The primary tongue (j = 1) at the paper's damping ratio; the secondary (j = 2) at
  // zeta 0.2, where the response to F_m through k(t) at f_m = f_n stays in contact.
  const struct {
    int j;
    double zeta;
  } tongues[] = {{1, 0.05}, {2, 0.2}};
  for (const auto& t : tongues) {
    const double centre = 2.0 * fn / t.j;
    double low = 0.0, high = 0.0, largest = 0.0;
    for (int i = -60; i <= 60; ++i) {
      const double hz = centre * (1.0 + 0.005 * i);
      const FloquetAnalysis f = NonImpactMultipliers(hz, t.zeta);
      largest = std::max(largest, f.multipliers[0].log_modulus);
      // Real multipliers: the indicator leaves 1 by far more than the round-off of a
      // complex pair's moduli (1e-12 here).
      if (TongueIndicator(f) > 1.0 + 1e-9) {
        if (low == 0.0) low = hz;
        high = hz;
      }
    }
    ASSERT_GT(high, 0.0) << "no tongue within +-30 % of 2 f_n / " << t.j;
    // Its middle moves from 2 f_n / j with the wave's depth (+-20 %) and, at j = 2, with
    // the damping's shift of the stiffness (zeta^2 = 4 %); measured 1-3 %.
    EXPECT_NEAR(0.5 * (low + high) / centre, 1.0, 0.05) << "tongue " << t.j;
    EXPECT_GT(high - low, 0.0) << "tongue " << t.j;
    if (t.j == 1) {
      EXPECT_GT(largest, 0.0) << "the primary tongue is unstable at zeta 0.05";
    }
  }
  // Between the tongues the multipliers are a complex pair.
  EXPECT_LT(TongueIndicator(NonImpactMultipliers(1.5 * fn, 0.05)), 1.0 + 1e-9);
}

TEST(MeshStiffness, IncommensurateMeshAndForcingAreRejectedNamingTheField) {
  MeshCase c;
  c.forcing_hz = 1000.0;
  c.mesh_hz = 1000.0 * std::numbers::sqrt2;
  try {
    Resolve(c);
    FAIL() << "accepted an incommensurate pair";
  } catch (const InvalidInputError& e) {
    ASSERT_EQ(e.violations().size(), 1u);
    EXPECT_EQ(e.violations()[0].field, "model.gear_pair.mesh_cycle.mesh_frequency_hz");
    EXPECT_NE(e.violations()[0].Description().find("never repeats"), std::string::npos)
        << e.violations()[0].Description();
  }
  c.contact_ratio = 2.5;
  c.mesh_hz = 3000.0;
  try {
    Resolve(c);
    FAIL() << "accepted a contact ratio of 2.5";
  } catch (const InvalidInputError& e) {
    EXPECT_EQ(e.violations()[0].field, "model.gear_pair.mesh_cycle.contact_ratio");
  }
}

TEST(MeshStiffness, ContactRatioFromGeometryMatchesTheTextbookValue) {
  // Two standard 20-tooth gears, 20 degrees, full-depth teeth (addendum = module): the
  // transverse contact ratio is 1.557 (e.g. KHK's gear-calculation tables).
  GearPairSpec gear;
  gear.pinion_teeth = gear.gear_teeth = 20;
  MeshCycleSpec mesh;
  ViolationCollector v;
  EXPECT_NEAR(internal::ContactRatioFromGeometry(gear, mesh, &v), 1.557, 5e-4);  // 3 decimals quoted
  EXPECT_TRUE(v.empty());
  // Pulling the gears apart shortens the path of contact.
  mesh.centre_distance_mm = 40.5;
  EXPECT_LT(internal::ContactRatioFromGeometry(gear, mesh, &v), 1.557);
}

}  // namespace
}  // namespace gearrattle::core
