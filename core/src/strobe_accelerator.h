// Internal: Newton steps on the stroboscopic map of a system's steady state. Plain
// iteration x_(n+1) = P(x_n) converges linearly, by the leading Floquet multiplier per
// period (0.74 for the idler train: 101 periods to 1e-13 of the backlash). Once it is
// plainly contracting onto a period-1 orbit, one period with its tangent map Phi = dP/dx
// gives the Newton step x* = x_n + (I - Phi)^-1 (P(x_n) - x_n), whose error is the square
// of x_n's; the plain iteration then goes on from x* and decides convergence as before
// (its test of P(x) against x is unchanged), so a step that misses costs periods, never
// a wrong answer.
//
// A step is taken only toward an attracting orbit: every multiplier of Phi inside the
// unit circle (Newton converges to unstable fixed points as readily, and plain iteration
// from this start would never reach those), and only a step of at most kMaxStepFactor
// times the last period's motion and kMaxStepLengths of the length scale (a step across a
// switch that the tangent map did not see lands where the linearisation does not hold).
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <optional>

#include "period_detection.h"
#include "system_orbit_observer.h"

namespace gearrattle::core::internal {

class StrobeAccelerator {
 public:
  using Vector = Eigen::VectorXd;

  // `enabled` false: WantsJump() is never true (the plain iteration, for comparison).
  // `tolerance`: the strobe test's, in the units of test.distance.
  StrobeAccelerator(const StrobeTest<Vector>& test, double tolerance, double length_scale,
                    bool enabled)
      : test_(test), tolerance_(tolerance), length_(length_scale), enabled_(enabled) {}

  // Whether the next period should be the tangent period of a Newton step: the last period
  // moved less than kMaxContraction of the one before, less than kStartFraction of the
  // length scale and more than kMinResidualFactor tolerances.
  bool WantsJump() const;
  // A plain period from `before` to `after`.
  void Observe(const Vector& before, const Vector& after);
  // The tangent period: `after` = P(before), `tangent` = dP/dx at `before`. The Newton
  // point, or nullopt when the step is refused (then `after` is the next state).
  std::optional<Vector> Jump(const Vector& before, const Vector& after,
                             const ScaledMatrix& tangent);

  int jumps() const { return jumps_; }

 private:
  // Steps start once a period moves the state by less than this fraction of the length
  // scale: the strobe map is smooth there unless the orbit grazes, and the squared error
  // (1e-6) is two steps from the exact tolerance of 1e-13.
  static constexpr double kStartFraction = 1e-3;
  static constexpr double kMaxStepFactor = 1e4;
  static constexpr double kMaxStepLengths = 0.1;
  // Attempts (taken or refused) per steady state: enough for 1e-3 -> 1e-6 -> 1e-12 -> done.
  static constexpr int kMaxAttempts = 4;
  // The last period must have moved less than this fraction of the one before: an
  // approach to a period-k cycle (k > 1) moves by the cycle's spread, nearly the same
  // every period (Newton on P would aim at the unstable period-1 orbit inside the cycle,
  // which the multiplier test and the final stability check refuse as well). A slow
  // period-1 approach (a multiplier near -1 beside a doubling) is where the steps pay
  // most, so the bound is close to 1.
  static constexpr double kMaxContraction = 0.999;
  // Within this many tolerances the plain periods that remain are few, and a solver whose
  // map carries noise near the tolerance (CVODE's adaptive steps make P(x) rough at its
  // error level) would have its Newton point set by the noise: seen, CVODE started on
  // its orbit took 22 periods with steps there against 12 without.
  static constexpr double kMinResidualFactor = 10.0;
  // Multipliers of modulus above this do not count as attracting.
  static constexpr double kMaxMultiplier = 1.0 - 1e-9;

  const StrobeTest<Vector>& test_;
  const double tolerance_, length_;
  const bool enabled_;
  double last_ = std::numeric_limits<double>::infinity();
  double previous_ = std::numeric_limits<double>::infinity();
  int periods_since_attempt_ = 1;
  int attempts_ = 0, jumps_ = 0;
};

}  // namespace gearrattle::core::internal
