// The closed-form arcs of the system engine (system_arc.h) against an independent
// integration of the same linear region, the state-transition matrix against finite
// differences, and the derivative bounds against the derivatives they bound; and the
// validation of systems (gearrattle/system.h).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <vector>

#include "gearrattle/input_error.h"
#include "gearrattle/system.h"
#include "system_arc.h"
#include "system_dynamics.h"

namespace gearrattle::core::internal {
namespace {

// Three coordinates: a chain with one clearance between 1 and 2 and one stop on 3.
// Stiffness and damping only where `full`; otherwise coordinate 1 is free of both (a
// free direction in the regions where its element is open) and coordinate 3 has damping
// but no stiffness (a damped direction with a zero eigenvalue).
SystemModel Chain(bool full) {
  SystemModel s;
  s.coordinates = {"q1", "q2", "q3"};
  s.mass = {{2.0, 0.1, 0.0}, {0.1, 1.0, 0.0}, {0.0, 0.0, 1.5}};
  if (full) {
    s.stiffness = {{300.0, -100.0, 0.0}, {-100.0, 250.0, -50.0}, {0.0, -50.0, 80.0}};
    s.damping = {{0.6, -0.2, 0.0}, {-0.2, 0.5, -0.1}, {0.0, -0.1, 0.3}};
  } else {
    s.stiffness = {{0.0, 0.0, 0.0}, {0.0, 250.0, 0.0}, {0.0, 0.0, 0.0}};
    s.damping = {{0.0, 0.0, 0.0}, {0.0, 0.5, 0.0}, {0.0, 0.0, 0.3}};
  }
  s.clearances = {{"gap12", {1.0, -1.0, 0.0}, 0.02, -0.03, 4000.0, 2.0},
                  {"stop3", {0.0, 0.0, 1.0}, 0.05, std::nullopt, 9000.0, 0.0}};
  s.forcing.frequency_hz = 1.3;
  s.forcing.mean = {0.0, 3.0, -1.0};
  s.forcing.harmonics = {{1, {5.0, 0.0, 2.0}, {0.0, 0.0, 1.0}}, {3, {0.0, 4.0, 1.0}, {0.5, 0.0, 0.0}}};
  return s;
}

// y' = A y + b(t) for the region, by the classical Runge-Kutta method in long double with
// 40,000 steps: its error, ~ (h |lambda|)^4 per unit of the solution over the span, is
// below 1e-13 here; long double keeps the sum of 40,000 steps at ~1e-16.
Eigen::VectorXd Integrate(const SystemDynamics& d, RegionKey key, double tau0,
                          const Eigen::VectorXd& q0, const Eigen::VectorXd& v0, double span) {
  using LMatrix = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  using LVector = Eigen::Matrix<long double, Eigen::Dynamic, 1>;
  const int n = d.size();
  const LMatrix mi = d.inverse_mass().cast<long double>();
  const LMatrix k = d.RegionStiffness(key).cast<long double>();
  const LMatrix c = d.RegionDamping(key).cast<long double>();
  const LVector offset = d.RegionOffsetForce(key).cast<long double>();
  auto force = [&](long double t) {
    LVector f = LVector::Zero(n);
    for (const ForcingTerm& term : d.forcing()) {
      for (int i = 0; i < n; ++i) {
        const std::complex<long double> a(term.amplitude(i).real(), term.amplitude(i).imag());
        const std::complex<long double> r(term.rate.real(), term.rate.imag());
        f(i) += (a * std::exp(r * t)).real();
      }
    }
    return f;
  };
  auto rhs = [&](long double t, const LVector& y) {
    LVector dy(2 * n);
    dy.head(n) = y.tail(n);
    dy.tail(n) = mi * (force(t) + offset - k * y.head(n) - c * y.tail(n));
    return dy;
  };
  LVector y(2 * n);
  y << q0.cast<long double>(), v0.cast<long double>();
  const int steps = 40000;
  const long double h = static_cast<long double>(span) / steps;
  long double t = tau0;
  for (int i = 0; i < steps; ++i) {
    const LVector k1 = rhs(t, y), k2 = rhs(t + h / 2, y + h / 2 * k1);
    const LVector k3 = rhs(t + h / 2, y + h / 2 * k2), k4 = rhs(t + h, y + h * k3);
    y += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    t += h;
  }
  return y.cast<double>();
}

struct RegionCase {
  std::string name;
  bool full;
  RegionKey key;
};

std::vector<RegionCase> Regions() {
  const RegionKey open = 0;
  const RegionKey gap_upper = WithState(0, 0, ElementState::kUpper);
  const RegionKey both = WithState(gap_upper, 1, ElementState::kUpper);
  const RegionKey gap_lower = WithState(0, 0, ElementState::kLower);
  return {{"all open, full matrices", true, open},
          {"gap at its upper stop, full matrices", true, gap_upper},
          {"both in contact, full matrices", true, both},
          {"all open: q1 free and undamped (a free direction)", false, open},
          {"gap at its lower stop, q1 held through the gap", false, gap_lower}};
}

// The closed form against the integration over 0.6 s (most of a forcing period, several
// periods of the stiffest mode), from a start inside the period. 1e-9 of the largest
// |q| and |q'| of the two: the integration's own error is far below; the closed form
// rounds to ~1e-14 of its terms.
TEST(SystemArc, TheClosedFormFollowsAnIndependentIntegrationInEveryKindOfRegion) {
  for (const RegionCase& c : Regions()) {
    SCOPED_TRACE(c.name);
    const SystemModel model = Chain(c.full);
    ValidateSystem(model);
    const SystemDynamics d(model);
    const RegionDecomposition& region = d.Region(c.key);
    ASSERT_TRUE(region.failure().empty()) << region.failure();
    const Eigen::VectorXd q0 = Eigen::Vector3d(0.01, -0.015, 0.04);
    const Eigen::VectorXd v0 = Eigen::Vector3d(0.2, -0.1, 0.05);
    const double tau0 = 0.137;
    const SystemArc arc(d, region, tau0, q0, v0);
    for (double span : {1e-6, 0.013, 0.6}) {
      const ArcPoint p = arc.At(span);
      const Eigen::VectorXd reference = Integrate(d, c.key, tau0, q0, v0, span);
      const double q_scale = std::max(q0.cwiseAbs().maxCoeff(), reference.head(3).cwiseAbs().maxCoeff());
      const double v_scale = std::max(v0.cwiseAbs().maxCoeff(), reference.tail(3).cwiseAbs().maxCoeff());
      EXPECT_LE((arc.Displacement(p) - reference.head(3)).cwiseAbs().maxCoeff(), 1e-9 * q_scale)
          << "span " << span;
      EXPECT_LE((arc.Velocity(p) - reference.tail(3)).cwiseAbs().maxCoeff(), 1e-9 * v_scale)
          << "span " << span;
    }
    const ArcPoint start = arc.At(0.0);
    EXPECT_LE((arc.Displacement(start) - q0).norm(), 1e-14);
    EXPECT_LE((arc.Velocity(start) - v0).norm(), 1e-14);
  }
}

// f(arc, gap) for an arc of every kind of region from one start state at tau0, with the
// functional of the gap q1 - q2.
template <typename F>
void ForEachRegionsGap(double tau0, F f) {
  for (const RegionCase& c : Regions()) {
    SCOPED_TRACE(c.name);
    const SystemModel model = Chain(c.full);
    const SystemDynamics d(model);
    const SystemArc arc(d, d.Region(c.key), tau0, Eigen::Vector3d(0.01, -0.015, 0.04),
                        Eigen::Vector3d(0.2, -0.1, 0.05));
    f(arc, arc.Functional(Eigen::Vector3d(1.0, -1.0, 0.0)));
  }
}

// The arc's start is evaluated by a shortcut (every exponential 1, every increment 0);
// its value and first three derivatives of a gap must be the general formula's in the
// limit s -> 0. At s = 1e-12 the general formula differs from the start by the next
// derivative times 1e-12 (below 1e-8 of each value's scale here) plus its rounding.
TEST(SystemArc, TheStartOfAnArcIsTheLimitOfTheGeneralFormula) {
  ForEachRegionsGap(0.137, [](const SystemArc& arc, const ArcFunctional& gap) {
    const ArcPoint start = arc.At(0.0), near = arc.At(1e-12);
    for (int n = 0; n <= 3; ++n) {
      const double scale = std::abs(arc.Value(gap, near, n)) + std::abs(arc.Value(gap, near, std::min(n + 1, 3)));
      EXPECT_NEAR(arc.Value(gap, start, n), arc.Value(gap, near, n), 1e-8 * scale) << "derivative " << n;
    }
    EXPECT_LE((arc.Acceleration(start) - arc.Acceleration(near)).cwiseAbs().maxCoeff(),
              1e-8 * arc.Acceleration(near).cwiseAbs().maxCoeff());
  });
}

// exp(A_R s) against central differences of the closed form in each of the 6 start
// components (step 1e-6 of the state; the map is affine, so the difference is exact but
// for rounding, ~1e-16 / 1e-6 = 1e-10 of the matrix).
TEST(SystemArc, TheTransitionMatrixIsTheDerivativeOfTheArcsEndByItsStart) {
  for (const RegionCase& c : Regions()) {
    SCOPED_TRACE(c.name);
    const SystemModel model = Chain(c.full);
    const SystemDynamics d(model);
    const RegionDecomposition& region = d.Region(c.key);
    const Eigen::VectorXd q0 = Eigen::Vector3d(0.01, -0.015, 0.04);
    const Eigen::VectorXd v0 = Eigen::Vector3d(0.2, -0.1, 0.05);
    const double span = 0.21;
    const Eigen::MatrixXd phi = SystemArc(d, region, 0.3, q0, v0).Transition(span);
    for (int j = 0; j < 6; ++j) {
      const double h = 1e-6;
      Eigen::VectorXd qp = q0, vp = v0, qm = q0, vm = v0;
      (j < 3 ? qp(j) : vp(j - 3)) += h;
      (j < 3 ? qm(j) : vm(j - 3)) -= h;
      const SystemArc plus(d, region, 0.3, qp, vp), minus(d, region, 0.3, qm, vm);
      Eigen::VectorXd yp(6), ym(6);
      yp << plus.Displacement(plus.At(span)), plus.Velocity(plus.At(span));
      ym << minus.Displacement(minus.At(span)), minus.Velocity(minus.At(span));
      const Eigen::VectorXd column = (yp - ym) / (2 * h);
      EXPECT_LE((column - phi.col(j)).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, phi.cwiseAbs().maxCoeff()))
          << "column " << j;
    }
  }
}

// The bounds on the gap's 2nd to 5th derivatives over a piece hold at 200 points of it
// (the 3rd derivative from Value, the 4th and 5th by differences of the 3rd: a bound may
// not be exceeded by more than that difference's error).
TEST(SystemArc, TheDerivativeBoundsHoldOverTheWholePiece) {
  ForEachRegionsGap(0.05, [](const SystemArc& arc, const ArcFunctional& gap) {
    for (double start : {0.0, 0.1, 0.4}) {
      const double h = 0.05;
      const ArcPoint left = arc.At(start);
      const double b2 = arc.DerivativeBound(gap, left, 2, h);
      const double b3 = arc.DerivativeBound(gap, left, 3, h);
      const double b4 = arc.DerivativeBound(gap, left, 4, h);
      const double b5 = arc.DerivativeBound(gap, left, 5, h);
      for (int i = 0; i <= 200; ++i) {
        const double s = start + h * i / 200.0;
        const ArcPoint p = arc.At(s);
        EXPECT_LE(std::abs(arc.Value(gap, p, 2)), b2 * (1 + 1e-12)) << s;
        EXPECT_LE(std::abs(arc.Value(gap, p, 3)), b3 * (1 + 1e-12)) << s;
        const double ds = 1e-6 * h;
        const double fourth = (arc.Value(gap, arc.At(s + ds), 3) - arc.Value(gap, arc.At(s - ds), 3)) / (2 * ds);
        EXPECT_LE(std::abs(fourth), b4 * (1 + 1e-4) + 1e-6 * b4) << s;
        // The 5th by second differences of the 3rd at 1e-3 of the piece: truncation
        // ~1e-7 of it, rounding 4 eps |f'''| / ds^2 (below 1e-6 b3 / h^2 here).
        const double d5 = 1e-3 * h;
        const double fifth = (arc.Value(gap, arc.At(s + d5), 3) - 2.0 * arc.Value(gap, p, 3) +
                              arc.Value(gap, arc.At(s - d5), 3)) / (d5 * d5);
        EXPECT_LE(std::abs(fifth), b5 * (1 + 1e-4) + 1e-6 * b3 / (h * h)) << s;
      }
    }
  });
}

std::vector<std::string> Fields(const SystemModel& s) {
  try {
    ValidateSystem(s);
  } catch (const InvalidInputError& e) {
    std::vector<std::string> fields;
    for (const FieldViolation& v : e.violations()) fields.push_back(v.field);
    return fields;
  }
  return {};
}

TEST(SystemValidation, NamesEveryBadFieldOfASystem) {
  EXPECT_TRUE(Fields(Chain(true)).empty());
  struct Bad {
    std::string field;
    void (*spoil)(SystemModel*);
  };
  const std::vector<Bad> cases = {
      {"system.mass", [](SystemModel* s) { s->mass[2][2] = -1.0; }},
      {"system.mass[0].values[1]", [](SystemModel* s) { s->mass[0][1] = 0.5; }},
      {"system.stiffness", [](SystemModel* s) { s->stiffness[0][0] = -400.0; }},
      {"system.damping[1].values", [](SystemModel* s) { s->damping[1].pop_back(); }},
      {"system.mass[1].values[1]", [](SystemModel* s) { s->mass[1][1] = std::nan(""); }},
      {"system.clearances[0].lower", [](SystemModel* s) { s->clearances[0].lower = 0.02; }},
      {"system.clearances[1].upper", [](SystemModel* s) { s->clearances[1].upper.reset(); }},
      {"system.clearances[0].stiffness", [](SystemModel* s) { s->clearances[0].stiffness = 0.0; }},
      {"system.clearances[1].direction", [](SystemModel* s) { s->clearances[1].direction = {0, 0, 0}; }},
      {"system.clearances[1].direction", [](SystemModel* s) { s->clearances[1].direction = {1, 0}; }},
      {"system.forcing.frequency_hz", [](SystemModel* s) { s->forcing.frequency_hz = 0.0; }},
      // Found by the request fuzzer: positive, but its period 1 / f overflows.
      {"system.forcing.frequency_hz", [](SystemModel* s) { s->forcing.frequency_hz = 2.4e-309; }},
      {"system.forcing.harmonics[1].order", [](SystemModel* s) { s->forcing.harmonics[1].order = 1; }},
      {"system.forcing.mean", [](SystemModel* s) { s->forcing.mean = {1.0}; }},
      {"system.coordinates", [](SystemModel* s) { s->coordinates.assign(33, "q"); }},
  };
  for (const Bad& bad : cases) {
    SystemModel s = Chain(true);
    bad.spoil(&s);
    const std::vector<std::string> fields = Fields(s);
    ASSERT_FALSE(fields.empty()) << bad.field;
    EXPECT_EQ(fields.front(), bad.field);
  }
}

// Nothing holds q1 - q2 + ... : with no stiffness, damping or element along a direction
// and a mean force along it, the motion drifts; the system is refused naming the mean.
TEST(SystemValidation, RefusesAMeanForceAlongADirectionNothingRestrains) {
  SystemModel s;
  s.coordinates = {"a", "b"};
  s.mass = {{1.0, 0.0}, {0.0, 1.0}};
  s.stiffness = {{1.0, 1.0}, {1.0, 1.0}};  // only a + b is stiff
  s.clearances = {{"stop", {1.0, 1.0}, 1.0, std::nullopt, 100.0, 0.0}};
  s.forcing.frequency_hz = 1.0;
  s.forcing.mean = {1.0, 0.0};  // pushes a - b too
  EXPECT_EQ(Fields(s), std::vector<std::string>{"system.forcing.mean"});
  s.forcing.mean = {1.0, 1.0};  // only along a + b: fine
  EXPECT_TRUE(Fields(s).empty());
}

}  // namespace
}  // namespace gearrattle::core::internal
