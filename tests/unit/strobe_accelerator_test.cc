// Newton steps on the stroboscopic map of systems (core/src/strobe_accelerator.h): the
// accelerated steady state is the plain iteration's orbit in fewer periods; a step is
// never taken toward an orbit that is not attracting, nor from an approach that is not
// contracting, so that a period-2 attractor stays period 2 (the gear-pair engine, which
// never steps, is the independent judge of the multiplicity).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "gearrattle/model.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/system.h"
#include "gearrattle/system_steady_state.h"
#include "strobe_accelerator.h"
#include "system_strobe.h"
#include "system_test_models.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

using internal::ScaledMatrix;
using internal::StrobeAccelerator;
using Vector = Eigen::VectorXd;

struct Case {
  std::string name;
  SystemModel model;
};

double LargestMultiplier(const SystemSteadyResult& r) {
  double largest = 0.0;
  for (const SystemMultiplier& mu : r.floquet.multipliers) {
    largest = std::max(largest, std::exp(mu.log_modulus));
  }
  return largest;
}

// The same orbit as the plain iteration: the plain iteration stops once a period moves the
// state by less than the tolerance, so its distance from the fixed point is at most
// tolerance * |mu| / (1 - |mu|) (|mu| the leading multiplier); the Newton point is far
// closer. So the two strobe states agree within tolerance / (1 - |mu|) (times 2 for the
// rounding of both), and take fewer periods with the steps.
TEST(StrobeAccelerator, NewtonStepsReachThePlainIterationsOrbitInFewerPeriods) {
  const std::vector<Case> cases = {
      {"idler train, 2400 Hz", IdlerTrain(2400.0)},
      {"idler train, 1500 Hz", IdlerTrain(1500.0)},
      {"NLvib 2-DOF, W = 0.65", Nlvib(0.65)},
      {"gear pair GSND alpha 0.5, 1 kHz",
       GearPairAsSystem(testing::PaperModel(0.5, DampingLaw::kNonlinear, 1000.0))}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    SystemSteadyOptions plain;
    plain.newton_acceleration = false;
    const SystemSteadyResult reference = SolveSystemSteadyState(c.model, plain);
    const SystemSteadyResult stepped = SolveSystemSteadyState(c.model, SystemSteadyOptions{});
    ASSERT_TRUE(reference.converged()) << reference.message;
    ASSERT_TRUE(stepped.converged()) << stepped.message;
    EXPECT_EQ(stepped.multiplicity, reference.multiplicity);
    EXPECT_GT(stepped.newton_steps, 0);
    EXPECT_LT(stepped.periods_to_converge, reference.periods_to_converge);
    const double mu = LargestMultiplier(reference);
    ASSERT_LT(mu, 1.0);
    const double tolerance = internal::SystemStrobeTolerance(c.model, plain.solver, 0.0);
    const double bound = 2.0 * tolerance / (1.0 - mu);
    const int n = c.model.size();
    double worst = 0.0;
    for (int i = 0; i < n; ++i) {
      worst = std::max(worst, std::abs(stepped.strobe_states.back()[i] -
                                       reference.strobe_states.back()[i]));
    }
    EXPECT_LE(worst, bound);
    EXPECT_EQ(stepped.floquet.stable, reference.floquet.stable);
    for (std::size_t e = 0; e < reference.clearances.size(); ++e) {
      EXPECT_EQ(stepped.clearances[e].entries_upper, reference.clearances[e].entries_upper);
      EXPECT_EQ(stepped.clearances[e].entries_lower, reference.clearances[e].entries_lower);
    }
    std::printf("[ measured ] %-32s periods %d -> %d with %d steps, |dq| %.1e (bound %.1e)\n",
                c.name.c_str(), reference.periods_to_converge, stepped.periods_to_converge,
                stepped.newton_steps, worst, bound);
  }
}

// Across the gear pair's period doubling (GSND alpha 0.5, 3050-3090 Hz; the flip is near
// 3067 Hz) the stepped system steady state has the gear-pair engine's multiplicity
// wherever that engine converges, period 2 below the flip and period 1 above it; and just
// above it, where a multiplier near -1 keeps the plain iteration from converging within
// its 2000 periods, the steps reach a stable period-1 orbit (the final stability check
// would have refused an unstable one).
TEST(StrobeAccelerator, KeepsTheMultiplicityAcrossAPeriodDoubling) {
  int doubled = 0, single = 0, only_with_steps = 0;
  for (double f = 3050.0; f <= 3090.0; f += 4.0) {
    SCOPED_TRACE("f = " + std::to_string(f));
    const Model model = testing::PaperModel(0.5, DampingLaw::kNonlinear, f);
    const SteadyStateResult pair = SolveSteadyState(model, SteadyStateOptions{});
    const SystemSteadyResult system = SolveSystemSteadyState(GearPairAsSystem(model), {});
    if (!pair.converged()) {
      if (system.converged()) {
        ++only_with_steps;
        EXPECT_GT(system.newton_steps, 0);
        EXPECT_EQ(system.multiplicity, 1);
        EXPECT_TRUE(system.floquet.stable);
      }
      continue;
    }
    ASSERT_TRUE(system.converged()) << system.message;
    EXPECT_EQ(system.multiplicity, pair.multiplicity);
    (pair.multiplicity == 2 ? doubled : single) += 1;
  }
  // Both sides of the flip, or the range tests nothing.
  EXPECT_GT(doubled, 0);
  EXPECT_GT(single, 0);
  std::printf("[ measured ] period 2 at %d, period 1 at %d, reached only with steps at %d\n",
              doubled, single, only_with_steps);
}

// The accelerator on a linear map P(x) = A x + b, whose fixed point (I - A)^-1 b one
// Newton step reaches exactly (to rounding).
struct LinearMap {
  Eigen::MatrixXd a;
  Vector b;
  Vector operator()(const Vector& x) const { return a * x + b; }
  ScaledMatrix Tangent() const {
    ScaledMatrix m(static_cast<int>(a.rows()));
    m.m = a;
    return m;
  }
};

internal::StrobeTest<Vector> UnitTest(double tolerance) {
  return internal::SystemStrobeTest(tolerance, 1.0, 1);
}

TEST(StrobeAccelerator, OneStepOnALinearContractionLandsOnItsFixedPoint) {
  LinearMap p{Eigen::MatrixXd(2, 2), Vector(2)};
  p.a << 0.5, 0.2, -0.1, 0.7;
  p.b << 0.01, -0.02;
  const internal::StrobeTest<Vector> test = UnitTest(1e-15);
  StrobeAccelerator accelerator(test, 1e-15, 1.0, true);
  Vector x = Vector::Zero(2);
  for (int i = 0; i < 40 && !accelerator.WantsJump(); ++i) {
    const Vector next = p(x);
    accelerator.Observe(x, next);
    x = next;
  }
  ASSERT_TRUE(accelerator.WantsJump());
  const std::optional<Vector> jumped = accelerator.Jump(x, p(x), p.Tangent());
  ASSERT_TRUE(jumped.has_value());
  const Vector fixed = (Eigen::MatrixXd::Identity(2, 2) - p.a).partialPivLu().solve(p.b);
  // A few ulps of the fixed point's size (2.9e-2): one LU solve of a well-conditioned 2x2.
  EXPECT_LE((*jumped - fixed).cwiseAbs().maxCoeff(), 1e-16);
  EXPECT_EQ(accelerator.jumps(), 1);
}

TEST(StrobeAccelerator, RefusesAStepTowardAFixedPointThatRepels) {
  LinearMap p{Eigen::MatrixXd(2, 2), Vector(2)};
  p.a << 0.5, 0.0, 0.0, -1.2;  // a flip multiplier outside the unit circle
  p.b << 0.01, 0.0;
  const internal::StrobeTest<Vector> test = UnitTest(1e-15);
  StrobeAccelerator accelerator(test, 1e-15, 1.0, true);
  const Vector x = Vector::Constant(2, 1e-4);
  EXPECT_FALSE(accelerator.Jump(x, p(x), p.Tangent()).has_value());
  EXPECT_EQ(accelerator.jumps(), 0);
}

TEST(StrobeAccelerator, WaitsForAContractionAndStopsNearTheTolerance) {
  const internal::StrobeTest<Vector> test = UnitTest(1e-12);
  StrobeAccelerator accelerator(test, 1e-12, 1.0, true);
  const Vector origin = Vector::Zero(2);
  auto moved = [](double d) { return Vector::Constant(2, d); };
  accelerator.Observe(origin, moved(1e-4));
  EXPECT_FALSE(accelerator.WantsJump());  // one period: no contraction measured yet
  accelerator.Observe(origin, moved(0.9995e-4));
  EXPECT_FALSE(accelerator.WantsJump());  // nearly the last: a 2-cycle's steady spread
  accelerator.Observe(origin, moved(0.5e-4));
  EXPECT_TRUE(accelerator.WantsJump());
  accelerator.Observe(origin, moved(0.4e-11));
  EXPECT_FALSE(accelerator.WantsJump());  // within 10 tolerances: plain periods finish
  StrobeAccelerator off(test, 1e-12, 1.0, false);
  off.Observe(origin, moved(1e-4));
  off.Observe(origin, moved(0.5e-4));
  EXPECT_FALSE(off.WantsJump());
}

}  // namespace
}  // namespace gearrattle::core
