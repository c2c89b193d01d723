// The power integrals of the rattle metrics in closed form (exponential_integrals.h,
// ContactMotion::PowerIntegrals, the kinetic energy of undamped free flight) against an
// independent computation: the 8-point Gauss-Legendre rule on the same closed-form arcs,
// which the metrics used before (issue 23) and the propagators still offer to tests.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <string>
#include <vector>

#include "exponential_integrals.h"
#include "gearrattle/model.h"
#include "gearrattle/steady_state.h"
#include "propagator.h"

namespace gearrattle::core::internal {
namespace {

using Complex = std::complex<double>;

// int_0^S e^(z s) ds by composite Gauss-Legendre in long double: 2000 pieces of at most
// |z| S / 2000 rad, each integrated to ~1e-30 relative by the 8-point rule; the sum of
// 16,000 terms in long double rounds to ~1e-17 relative.
std::complex<long double> ReferenceExponentialIntegral(Complex z, double span) {
  const std::complex<long double> zl(z.real(), z.imag());
  const int pieces = 2000;
  const long double h = static_cast<long double>(span) / pieces;
  std::complex<long double> sum = 0;
  for (int p = 0; p < pieces; ++p) {
    const long double mid = (p + 0.5L) * h;
    for (int i = 0; i < GaussLegendre8::kNodes; ++i) {
      const long double s = mid + 0.5L * h * GaussLegendre8::kNode[i];
      sum += 0.5L * h * GaussLegendre8::kWeight[i] * std::exp(zl * s);
    }
  }
  return sum;
}

// The closed form against the reference over the regimes an arc meets: a zero rate (a
// harmonic times its own conjugate), rates far below 1 / S (short arcs: the series), the
// series radius itself, and decaying oscillations many periods long (the exponential).
// Tolerance 1e-14 relative to the integral of |e^(z s)|: the closed form rounds to a few
// ulps of its terms, the reference (GaussLegendre8's 16-digit nodes) to ~1e-16.
TEST(ExponentialIntegrals, IntegralOfAnExponentialMatchesQuadratureInEveryRegime) {
  const double span = 1e-3;
  const std::vector<Complex> rates = {
      {0.0, 0.0},       {1e-9, 0.0},       {0.0, 1e-6},       {-1e-3, 2e-3},
      {-1964.0, 0.0},   {0.0, 1999.0},     {0.0, 2001.0},     {-1964.0, 39236.0},
      {-3928.0, 78472.0}, {-1964.0, -39110.0}, {3928.0, 0.0}, {-3928.0, 0.0}};
  for (const Complex z : rates) {
    SCOPED_TRACE("z = (" + std::to_string(z.real()) + ", " + std::to_string(z.imag()) + ")");
    const Complex closed = IntegralOfExponential(z, span);
    const std::complex<long double> reference = ReferenceExponentialIntegral(z, span);
    // int_0^S |e^(z s)| ds = int_0^S e^(Re(z) s) ds.
    const double magnitude =
        z.real() != 0.0 ? std::expm1(z.real() * span) / z.real() : span;
    EXPECT_LE(std::abs(Complex(static_cast<double>(reference.real()),
                               static_cast<double>(reference.imag())) - closed),
              1e-14 * magnitude);
  }
  EXPECT_EQ(IntegralOfExponential(Complex(0.0, 0.0), span), Complex(span, 0.0));
}

// int Re[a e^(z s)] Re[b e^(y s)] against the same product summed at Gauss nodes in
// long double; 1e-14 of int |a| |b| e^(Re(z + y) s) for the reason above.
TEST(ExponentialIntegrals, IntegralOfAProductOfTwoTermsMatchesQuadrature) {
  const double span = 2.5e-4;
  const ExponentialTerm transient{{3e-3, -1e-3}, {-1964.0, 39236.0}};
  const ExponentialTerm harmonic{{-2e-4, 5e-4}, {0.0, 125.66}};
  const ExponentialTerm fast{{1e-4, 1e-4}, {0.0, 40000.0}};
  const std::vector<std::pair<ExponentialTerm, ExponentialTerm>> pairs = {
      {transient, transient}, {transient, harmonic}, {harmonic, harmonic},
      {transient, fast},      {fast, fast},          {harmonic, fast}};
  for (const auto& [a, b] : pairs) {
    const int pieces = 4000;
    const long double h = static_cast<long double>(span) / pieces;
    long double reference = 0.0L, scale = 0.0L;
    for (int p = 0; p < pieces; ++p) {
      const long double mid = (p + 0.5L) * h;
      for (int i = 0; i < GaussLegendre8::kNodes; ++i) {
        const long double s = mid + 0.5L * h * GaussLegendre8::kNode[i];
        const long double w = 0.5L * h * GaussLegendre8::kWeight[i];
        auto value = [s](const ExponentialTerm& t) {
          const std::complex<long double> c(t.coefficient.real(), t.coefficient.imag());
          const std::complex<long double> z(t.rate.real(), t.rate.imag());
          return c * std::exp(z * s);
        };
        reference += w * value(a).real() * value(b).real();
        scale += w * std::abs(value(a)) * std::abs(value(b));
      }
    }
    EXPECT_NEAR(IntegralOfProduct(a, b, span), static_cast<double>(reference),
                1e-14 * static_cast<double>(scale));
  }
}

// An observer that takes both: the propagator's per-arc power integrals and its
// quadrature nodes, over the same pass.
class PowerAndQuadrature final : public PropagationObserver {
 public:
  explicit PowerAndQuadrature(const Model& model) : model_(model) {}
  bool WantsPower() const override { return true; }
  void OnPower(double input, double dissipated) override {
    power_input += input;
    power_dissipated += dissipated;
  }
  bool WantsQuadrature() const override { return true; }
  void OnQuadratureNode(Region region, double tau, double weight, double /*x*/,
                        double v) override {
    quadrature_input += weight * model_.Force(tau) * v;
    quadrature_dissipated += weight * model_.DampingIn(region) * v * v;
    work_scale += weight * std::abs(model_.Force(tau) * v);
  }
  double power_input = 0.0, power_dissipated = 0.0;
  double quadrature_input = 0.0, quadrature_dissipated = 0.0, work_scale = 0.0;

 private:
  const Model& model_;
};

struct PowerCase {
  std::string name;
  GearPairSpec gear;
  LoadingSpec loading;
  DampingLaw law = DampingLaw::kNonlinear;
};

std::vector<PowerCase> Cases() {
  std::vector<PowerCase> cases;
  for (DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    for (double alpha : {0.5, 0.996, 2.0}) {
      PowerCase c{std::string(law == DampingLaw::kNonlinear ? "GSND" : "GSLD") + " alpha " +
                      std::to_string(alpha), {}, {}, law};
      c.loading.load_ratio = alpha;
      cases.push_back(c);
    }
  }
  PowerCase harmonics{"three harmonics at 200 Hz", {}, {}};
  harmonics.loading.load_ratio = 0.5;
  harmonics.loading.frequency_hz = 200.0;
  harmonics.loading.harmonics = {{2, 300.0, 0.5}, {3, 100.0, 1.0}};
  cases.push_back(harmonics);
  harmonics.name = "three harmonics, c_f = 50 N s/m (damped free flight)";
  harmonics.gear.free_flight_damping_n_s_per_m = 50.0;
  cases.push_back(harmonics);
  PowerCase mesh{"mesh wave K1/K2 with a transmission error", {}, {}};
  MeshCycleSpec cycle;
  cycle.mesh_frequency_hz = 4000.0;
  cycle.single_tooth_stiffness_n_per_m = 0.8e8;
  cycle.double_tooth_stiffness_n_per_m = 1.2e8;
  cycle.transmission_error_harmonics = {{1, 2e-6, 0.3}};
  mesh.gear.mesh_cycle = cycle;
  mesh.loading.load_ratio = 0.5;
  mesh.loading.frequency_hz = 2000.0;
  cases.push_back(mesh);
  return cases;
}

// Over one steady orbit, walked once more from its strobe point, the per-arc closed
// forms sum to what the quadrature of the same arcs gives. The two differ by rounding:
// the quadrature sums ~10^4 node values, each to a few ulps of |F x'| there, so its sum
// is accurate to ~1e-14 of the integral of |F x'| (the work scale); the closed forms are
// a few dozen terms per arc. Allowed: 1e-12 of the work scale.
TEST(ClosedFormPower, EveryArcsIntegralsSumToTheQuadratureOfTheSameOrbit) {
  for (const PowerCase& c : Cases()) {
    SCOPED_TRACE(c.name);
    const Model model = ResolveModel(c.gear, c.loading, c.law).model;
    SteadyStateOptions options;
    options.keep_orbit_samples = false;
    const SteadyStateResult steady = SolveSteadyState(model, options);
    ASSERT_TRUE(steady.converged()) << steady.BriefReport();
    auto propagator = MakeExactPropagator(model);
    PhaseState phase{steady.poincare_points.back(), Region::kFreeFlight};
    phase.region = InitialRegion(model, phase.state, model.phase_rad);
    PowerAndQuadrature observer(model);
    for (int p = 0; p < steady.multiplicity; ++p) {
      ASSERT_EQ(propagator->Advance(p, 0.0, model.Period(), &phase, &observer, nullptr),
                RunOutcome::kCompleted);
    }
    const double tolerance = 1e-12 * observer.work_scale;
    EXPECT_NEAR(observer.power_input, observer.quadrature_input, tolerance);
    EXPECT_NEAR(observer.power_dissipated, observer.quadrature_dissipated, tolerance);
    // The metrics of the steady state are the same closed forms, per unit time.
    EXPECT_NEAR(steady.metrics.input_power_w * steady.metrics.duration_s,
                observer.quadrature_input, tolerance);
    std::printf("[ measured ] %-52s closed - quadrature: W_in %.1e, W_diss %.1e of scale\n",
                c.name.c_str(),
                std::abs(observer.power_input - observer.quadrature_input) / observer.work_scale,
                std::abs(observer.power_dissipated - observer.quadrature_dissipated) /
                    observer.work_scale);
  }
}

}  // namespace
}  // namespace gearrattle::core::internal

namespace gearrattle::core::internal {
namespace {

// CVODE integrates the same two integrals as quadratures of its own steps (CVODES:
// integrands evaluated once per step, outside the error test). Against the closed forms,
// on the six paper cases and the multi-harmonic ones: CVODE's states are accurate to
// ~1e-8 b at its default tolerances (docs/validation.md), and the integrals of F x' and
// c x'^2 follow them to about that relative accuracy of the work scale; allowed 1e-7.
TEST(ClosedFormPower, CvodeQuadraturesAgreeWithTheClosedForms) {
  for (const PowerCase& c : Cases()) {
    SCOPED_TRACE(c.name);
    const Model model = ResolveModel(c.gear, c.loading, c.law).model;
    SteadyStateOptions options;
    options.keep_orbit_samples = false;
    const SteadyStateResult exact = SolveSteadyState(model, options);
    options.solver.kind = SolverKind::kCvode;
    const SteadyStateResult cvode = SolveSteadyState(model, options);
    ASSERT_TRUE(exact.converged() && cvode.converged());
    ASSERT_EQ(exact.multiplicity, cvode.multiplicity);
    const OrbitMetrics& e = exact.metrics;
    const OrbitMetrics& n = cvode.metrics;
    double largest_force = std::abs(model.mean_force_n) + model.force_amplitude_n;
    for (const ForceHarmonic& h : model.harmonics) largest_force += std::abs(h.amplitude_n);
    const double scale = largest_force * (e.x_max_m - e.x_min_m) / e.duration_s;
    EXPECT_NEAR(n.input_power_w, e.input_power_w, 1e-7 * scale);
    EXPECT_NEAR(n.dissipated_power_w, e.dissipated_power_w, 1e-7 * scale);
    std::printf("[ measured ] %-52s CVODE - exact: P_in %.1e, P_diss %.1e of scale\n",
                c.name.c_str(), std::abs(n.input_power_w - e.input_power_w) / scale,
                std::abs(n.dissipated_power_w - e.dissipated_power_w) / scale);
  }
}

}  // namespace
}  // namespace gearrattle::core::internal
