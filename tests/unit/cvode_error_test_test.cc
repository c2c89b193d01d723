// Components out of CVODE's error test (CvodeIntegrator: an absolute tolerance of
// +infinity). A damped forced oscillator carries its variational equations Phi out of the
// test: whatever Phi holds, the state takes the same steps and reaches the same state,
// to the bit (Phi neither enters the state's equation nor the error norm); with Phi in the
// test, scaling Phi changes where the state ends. (Step counts themselves are no measure
// of the test: CVODE's order and step selection here answer a change of the weights in
// the last bits with a different step sequence, 888 to 1099 steps for the same
// tolerance.) The weights keep the tested components' norm their own, and Phi, carried
// along with the state's steps, still is the oscillator's state-transition matrix.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <vector>

#include "cvode_integrator.h"
#include "gearrattle/solver_options.h"

namespace gearrattle::core::internal {
namespace {

// x'' + 2 zeta w x' + w^2 x = cos(0.3 w t), and with `tangent` the two columns of
// Phi' = J Phi beside it.
class Oscillator final : public OdeSystem {
 public:
  static constexpr double kW = 40.0, kZeta = 0.05;
  explicit Oscillator(bool tangent) : tangent_(tangent) {}
  int size() const { return tangent_ ? 6 : 2; }
  void RightHandSide(double t, const double* y, double* y_dot) const override {
    y_dot[0] = y[1];
    y_dot[1] = std::cos(0.3 * kW * t) - 2.0 * kZeta * kW * y[1] - kW * kW * y[0];
    for (int c = 2; tangent_ && c < 6; c += 2) {
      y_dot[c] = y[c + 1];
      y_dot[c + 1] = -2.0 * kZeta * kW * y[c + 1] - kW * kW * y[c];
    }
  }
  bool RootFunctions(double /*t*/, const double* /*y*/, double* /*g*/,
                     int /*count*/) const override {
    return true;
  }
  void Jacobian(double /*t*/, const double* /*y*/, double* /*jacobian*/) const override {}

 private:
  bool tangent_;
};

struct Integration {
  std::int64_t steps = 0;
  std::vector<double> y;
};

// From x = 1 mm at rest, with Phi = phi_scale I beside it for a system with the tangent.
Integration Integrate(const Oscillator& system, const std::vector<double>& atol, double t_end,
                      double phi_scale = 1.0) {
  CvodeOptions options;  // Adams, rtol 1e-10
  CvodeIntegrator integrator(&system, system.size(), options, atol);
  EXPECT_TRUE(integrator.ready()) << integrator.failure();
  Integration run;
  run.y.assign(static_cast<std::size_t>(system.size()), 0.0);
  run.y[0] = 1e-3;
  if (system.size() == 6) run.y[2] = run.y[5] = phi_scale;
  EXPECT_TRUE(integrator.Restart(0.0, t_end, run.y.data()));
  double t = 0.0;
  for (int i = 0; i < 1000000; ++i) {
    const auto step = integrator.Step(t_end, &t, run.y.data());
    EXPECT_NE(step, CvodeIntegrator::StepResult::kFailure) << integrator.failure();
    if (step != CvodeIntegrator::StepResult::kStep) break;
  }
  std::int64_t rhs = 0;
  EXPECT_TRUE(integrator.Counters(&run.steps, &rhs));
  return run;
}

constexpr double kTEnd = 2.0;  // ~13 periods of the oscillator: its transient and forcing
constexpr double kAtol = 1e-15, kAtolV = 1e-15 * Oscillator::kW;

TEST(CvodeErrorTest, WhatUntestedComponentsHoldDoesNotSteerTheState) {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> untested = {kAtol, kAtolV, inf, inf, inf, inf};
  const Integration unit = Integrate(Oscillator(true), untested, kTEnd, 1.0);
  const Integration large = Integrate(Oscillator(true), untested, kTEnd, 1e3);
  EXPECT_EQ(unit.steps, large.steps);
  EXPECT_EQ(unit.y[0], large.y[0]);
  EXPECT_EQ(unit.y[1], large.y[1]);
  // In the test, Phi's size moves the steps.
  const std::vector<double> tested = {kAtol, kAtolV, 1e-11, 1e-11 * Oscillator::kW,
                                      1e-11 / Oscillator::kW, 1e-11};
  const Integration tested_unit = Integrate(Oscillator(true), tested, kTEnd, 1.0);
  const Integration tested_large = Integrate(Oscillator(true), tested, kTEnd, 1e3);
  std::printf("[ measured ] steps, Phi = I / 1000 I: untested %lld / %lld, tested %lld / %lld\n",
              static_cast<long long>(unit.steps), static_cast<long long>(large.steps),
              static_cast<long long>(tested_unit.steps),
              static_cast<long long>(tested_large.steps));
  EXPECT_NE(tested_unit.y[0], tested_large.y[0]);
}

// The weights keep the tested components' norm their own: the weighted RMS over all six
// components of any error equals the RMS over the two tested ones with CVODE's plain
// weights 1 / (rtol |y| + atol), to rounding (a few ulps: 1e-15 relative); and a
// non-finite state is refused, as CVODE's own tolerances refuse it.
TEST(CvodeErrorTest, TheWeightsKeepTheTestedComponentsNormTheirOwn) {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> atol = {1e-15, 4e-14, inf, inf, inf, inf};
  const double rtol = 1e-10, scale = std::sqrt(6.0 / 2.0);
  const double y[6] = {3e-5, -0.2, 0.7, -12.0, 1e-4, 0.9};
  const double error[6] = {2e-15, -5e-12, 1e-3, 0.5, -2e-2, 7.0};  // Phi's errors large
  double w[6];
  ASSERT_TRUE(TestedErrorWeights(y, atol, rtol, scale, w));
  double all = 0.0, tested = 0.0;
  for (int i = 0; i < 6; ++i) all += (error[i] * w[i]) * (error[i] * w[i]);
  for (int i = 0; i < 2; ++i) {
    const double plain = 1.0 / (rtol * std::abs(y[i]) + atol[static_cast<std::size_t>(i)]);
    tested += (error[i] * plain) * (error[i] * plain);
  }
  EXPECT_NEAR(std::sqrt(all / 6.0), std::sqrt(tested / 2.0), 1e-15 * std::sqrt(tested / 2.0));
  const double bad[6] = {inf, 0.0, 0.0, 0.0, 0.0, 0.0};
  EXPECT_FALSE(TestedErrorWeights(bad, atol, rtol, scale, w));
}

TEST(CvodeErrorTest, UntestedVariationalEquationsStillGiveTheStateTransitionMatrix) {
  const double inf = std::numeric_limits<double>::infinity();
  const Integration carried =
      Integrate(Oscillator(true), {kAtol, kAtolV, inf, inf, inf, inf}, kTEnd);
  // Phi(t) of x'' + 2 zeta w x' + w^2 x = 0 in closed form.
  const double w = Oscillator::kW, zeta = Oscillator::kZeta;
  const double sigma = zeta * w, wd = w * std::sqrt(1.0 - zeta * zeta);
  const double e = std::exp(-sigma * kTEnd), c = std::cos(wd * kTEnd), s = std::sin(wd * kTEnd);
  const double phi[4] = {e * (c + sigma / wd * s), -e * w * w / wd * s,  // column of x0
                         e * s / wd, e * (c - sigma / wd * s)};          // column of v0
  // Scales: Phi_11 and Phi_22 are O(e), Phi_21 O(e w), Phi_12 O(e / w). The local
  // tolerance of 1e-10 accumulates over ~1000 steps and 13 oscillations to ~1e-7 of each
  // (measured: 4e-8); 1e-6 leaves a factor of ten, and an unintegrated or wrongly
  // integrated Phi is off by O(1).
  const double scale[4] = {e, e * w, e / w, e};
  double worst = 0.0;
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(carried.y[2 + i], phi[i], 1e-6 * scale[i]) << "Phi entry " << i;
    worst = std::max(worst, std::abs(carried.y[2 + i] - phi[i]) / scale[i]);
  }
  std::printf("[ measured ] Phi against its closed form: %.1e of each entry's scale\n", worst);
}

}  // namespace
}  // namespace gearrattle::core::internal
