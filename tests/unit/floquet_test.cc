// Floquet multipliers of steady-state orbits, against independent truth: the
// determinant identity (Liouville's formula across the arcs, with saltations of unit
// determinant), the closed form of the linear oscillator, central finite differences of
// the stroboscopic map, and the CVODE path's variational equations.
#include <gtest/gtest.h>

#include <cstdio>

#include <cmath>
#include <complex>
#include <numbers>

#include "gearrattle/steady_state.h"
#include "stroboscopic_map.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

struct Case {
  double frequency_hz;
  double load_ratio;
};

// Impacting orbits that both laws settle on: single- and double-sided, period 1 and 2,
// below the linear resonance and at it (about 5.5 kHz at the defaults).
constexpr Case kImpactCases[] = {{1000.0, 0.5}, {3100.0, 0.5}, {3100.0, 0.8},
                                 {5500.0, 0.8}, {5500.0, 2.0}};
// Plus the paper's 20 Hz, where the multipliers (~1e-38) are too small for finite
// differences or CVODE's tolerances, but not for the determinant identity.
constexpr Case kDeterminantCases[] = {{20.0, 0.5},   {1000.0, 0.5}, {3100.0, 0.5},
                                      {3100.0, 0.8}, {5500.0, 0.8}, {5500.0, 2.0}};

SteadyStateResult Solve(const Model& model, SolverKind kind = SolverKind::kExact) {
  SteadyStateOptions options;
  options.solver.kind = kind;
  options.keep_orbit_samples = false;
  options.samples_per_period = 256;
  return SolveSteadyState(model, options);
}

double ContactTime(const SteadyStateResult& r) {
  return (r.metrics.fraction_driving_contact + r.metrics.fraction_driven_contact) *
         r.metrics.duration_s;
}

// det M = exp(-(c/m) * time with the damper engaged): the trace of the arcs' system
// matrix is -(c/m) in contact and 0 in free flight (GSND), and every saltation matrix
// has determinant 1 (the vector field's acceleration jumps, the position does not).
TEST(Floquet, DeterminantIsTheDampingDecayOverTheContactTimeUnderGsnd) {
  for (const Case& c : kDeterminantCases) {
    const Model model = testing::PaperModel(c.load_ratio, DampingLaw::kNonlinear, c.frequency_hz);
    const SteadyStateResult r = Solve(model);
    ASSERT_TRUE(r.converged()) << c.frequency_hz << " Hz: " << r.BriefReport();
    ASSERT_TRUE(r.floquet.computed);
    ASSERT_NE(r.metrics.status, ImpactStatus::kNonImpact) << c.frequency_hz << " Hz";
    const double expected = -(model.damping_n_s_per_m / model.mass_kg) * ContactTime(r);
    // Round-off: a few ulps per arc of the switch times and the closed-form matrices;
    // the contact fractions are sums of exact switch times (relative error ~1e-14).
    EXPECT_NEAR(r.floquet.log_determinant, expected, 1e-10 * std::abs(expected))
        << c.frequency_hz << " Hz, alpha " << c.load_ratio;
    EXPECT_LT(r.floquet.log_determinant, 0.0);
  }
}

TEST(Floquet, DeterminantIsTheDampingDecayOverTheWholeOrbitUnderGsld) {
  for (const Case& c : kDeterminantCases) {
    const Model model = testing::PaperModel(c.load_ratio, DampingLaw::kLinear, c.frequency_hz);
    const SteadyStateResult r = Solve(model);
    ASSERT_TRUE(r.converged()) << c.frequency_hz << " Hz: " << r.BriefReport();
    const double expected = -(model.damping_n_s_per_m / model.mass_kg) * r.metrics.duration_s;
    // As above: the only error is round-off in the arcs' closed forms.
    EXPECT_NEAR(r.floquet.log_determinant, expected, 1e-10 * std::abs(expected));
  }
}

// Teeth that never separate: the orbit of a damped linear oscillator, whose monodromy
// over one period is exp(A T) with eigenvalues exp((-zeta w_n +- i w_d) T).
TEST(Floquet, NonImpactOrbitHasTheLinearOscillatorsMultipliers) {
  const Case cases[] = {{20.0, 2.0}, {2000.0, 5.0}, {9000.0, 5.0}};
  for (const Case& c : cases) {
    for (DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
      const Model model = testing::PaperModel(c.load_ratio, law, c.frequency_hz);
      const SteadyStateResult r = Solve(model);
      ASSERT_TRUE(r.converged());
      ASSERT_EQ(r.metrics.status, ImpactStatus::kNonImpact) << c.frequency_hz << " Hz";
      ASSERT_EQ(r.multiplicity, 1);
      const double zeta = model.DampingRatio();
      const double wn = model.NaturalFrequency();
      const double wd = wn * std::sqrt(1.0 - zeta * zeta);
      const double T = model.Period();
      const double log_modulus = -zeta * wn * T;
      for (const FloquetMultiplier& mu : r.floquet.multipliers) {
        // Both multipliers share the modulus; relative round-off of the closed form.
        EXPECT_NEAR(mu.log_modulus, log_modulus, 1e-11 * std::abs(log_modulus));
      }
      // The argument: the first of the pair has im >= 0, so it is e^(+i w_d T) or its
      // conjugate, whichever lies in the upper half plane. Compared on the unit circle
      // so that the 2 pi wrapping does not matter; w_d T reaches ~2000 rad at 20 Hz,
      // whose own rounding is ~1e-13 rad.
      const std::complex<double> phase(r.floquet.multipliers[0].re,
                                       r.floquet.multipliers[0].im);
      std::complex<double> expected = std::polar(1.0, wd * T);
      if (expected.imag() < 0) expected = std::conj(expected);
      if (std::abs(phase) > 0.0) {
        EXPECT_LT(std::abs(phase / std::abs(phase) - expected), 1e-9) << c.frequency_hz << " Hz";
      }
      EXPECT_TRUE(r.floquet.stable);
      EXPECT_FALSE(r.floquet.grazing);
    }
  }
}

// The monodromy is the Jacobian of P^k; central differences of the map itself (the
// propagator, without any tangent) must give the same matrix.
TEST(Floquet, MonodromyMatchesCentralDifferencesOfTheStroboscopicMap) {
  for (DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    for (const Case& c : kImpactCases) {
      const Model model = testing::PaperModel(c.load_ratio, law, c.frequency_hz);
      const SteadyStateResult r = Solve(model);
      ASSERT_TRUE(r.converged());
      // Steps of 1e-6 b in x and 1e-6 b w_n in v: truncation error ~h^2 |P'''| and
      // rounding ~1e-16 b / h, both near 1e-10 relative. The orbit must stay clear of
      // grazing by far more than the step, or the differences straddle a kink.
      const double hx = 1e-6 * model.half_backlash_m;
      const double hv = hx * model.NaturalFrequency();
      ASSERT_GT(r.metrics.grazing_margin_m, 100 * hx) << c.frequency_hz << " Hz";

      internal::StroboscopicMap map(model, SolverOptions{});
      const State z = r.poincare_points.back();
      auto image = [&](double dx, double dv) {
        internal::StroboscopicMap::Image out;
        EXPECT_EQ(map.Apply({z.x_m + dx, z.v_m_s + dv}, r.multiplicity, false, &out, nullptr),
                  RunOutcome::kCompleted);
        return out.state;
      };
      const State px = image(hx, 0), mx = image(-hx, 0), pv = image(0, hv), mv = image(0, -hv);
      const double fd[4] = {(px.x_m - mx.x_m) / (2 * hx), (pv.x_m - mv.x_m) / (2 * hv),
                            (px.v_m_s - mx.v_m_s) / (2 * hx), (pv.v_m_s - mv.v_m_s) / (2 * hv)};
      const double scale = std::exp(r.floquet.monodromy_log_scale);
      // Entries compared in the scaled units (x / b, v / (b w_n)), so that the four
      // entries are of one size; the tolerance is relative to the largest.
      const double unit[4] = {1.0, model.NaturalFrequency(), 1.0 / model.NaturalFrequency(), 1.0};
      double largest = 0.0;
      for (int i = 0; i < 4; ++i) largest = std::max(largest, std::abs(fd[i] / unit[i]));
      for (int i = 0; i < 4; ++i) {
        const double exact = r.floquet.monodromy[i] * scale / unit[i];
        // 1e-6: a thousand times the expected finite-difference error above.
        EXPECT_NEAR(exact, fd[i] / unit[i], 1e-6 * largest)
            << "entry " << i << " at " << c.frequency_hz << " Hz, alpha " << c.load_ratio;
      }
    }
  }
}

// CVODE integrates the variational equations beside the state and applies the general
// saltation matrix at every switch; it must agree with the closed forms.
TEST(Floquet, CvodeVariationalEquationsAgreeWithTheExactMonodromy) {
  for (const Case& c : kImpactCases) {
    const Model model = testing::PaperModel(c.load_ratio, DampingLaw::kNonlinear, c.frequency_hz);
    const SteadyStateResult exact = Solve(model);
    const SteadyStateResult cvode = Solve(model, SolverKind::kCvode);
    ASSERT_TRUE(exact.converged());
    ASSERT_TRUE(cvode.converged()) << cvode.BriefReport();
    ASSERT_EQ(cvode.multiplicity, exact.multiplicity);
    for (int i = 0; i < 2; ++i) {
      // CVODE's default tolerances (rtol 1e-10) integrate the tangent to ~1e-8 relative
      // per period; 1e-5 in ln|mu| leaves room for the switch-time error's effect.
      EXPECT_NEAR(cvode.floquet.multipliers[i].log_modulus,
                  exact.floquet.multipliers[i].log_modulus, 1e-5)
          << "multiplier " << i << " at " << c.frequency_hz << " Hz, alpha " << c.load_ratio;
      std::printf("[ measured ] %7.1f Hz alpha %.3f multiplier %d: ln|mu| %+.6f, CVODE - exact %.1e\n",
                  c.frequency_hz, c.load_ratio, i, exact.floquet.multipliers[i].log_modulus,
                  cvode.floquet.multipliers[i].log_modulus - exact.floquet.multipliers[i].log_modulus);
    }
    EXPECT_EQ(cvode.floquet.stable, exact.floquet.stable);
  }
}

}  // namespace
}  // namespace gearrattle::core
