// The two bracketed root finders: same contract (the earliest point found on hi's side,
// within the tolerance of the sign change), the slope-aided one in fewer evaluations.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <utility>

#include "bracketed_root.h"

namespace gearrattle::core::internal {
namespace {

// A time-like tolerance: 4 ulps of 3, as TimeTolerance gives for t ~ 3 s.
const double kTolerance = TimeTolerance(3.0);

TEST(BracketedRoot, BothFindersReturnThePointJustPastTheSignChange) {
  // sin falls through zero at pi; the answer is on hi's side (sin <= 0) within tolerance.
  int plain_calls = 0, slope_calls = 0;
  const double plain = FindSignChange(
      [&](double t) { ++plain_calls; return std::sin(t); }, 3.0, 3.3, std::sin(3.0),
      std::sin(3.3), kTolerance);
  const double with_slope = FindSignChangeWithSlope(
      [&](double t) { ++slope_calls; return std::pair(std::sin(t), std::cos(t)); }, 3.0, 3.3,
      std::sin(3.0), std::cos(3.0), kTolerance);
  for (double t : {plain, with_slope}) {
    EXPECT_LE(std::sin(t), 0.0);
    EXPECT_LE(std::abs(t - std::numbers::pi), kTolerance);
  }
  // Newton's quadratic convergence: strictly fewer evaluations than regula falsi here.
  EXPECT_LT(slope_calls, plain_calls);
}

TEST(BracketedRoot, SlopeFinderFallsBackToBisectionAtAFlatRoot) {
  // (t - 1)^3 has a zero slope at its root: Newton only creeps (each step a third of the
  // way), so the halving rule must take over; the result still meets the tolerance.
  auto cube = [](double t) {
    const double d = t - 1.0;
    return std::pair(d * d * d, 3.0 * d * d);
  };
  const double t = FindSignChangeWithSlope(cube, 0.25, 2.0, cube(0.25).first, cube(0.25).second,
                                           TimeTolerance(1.0));
  EXPECT_GE(cube(t).first, 0.0);
  // The cube has the sign of t - 1 wherever it does not underflow (|t - 1| > 1e-100), so
  // the bracket's end lies within the tolerance of 1.
  EXPECT_LE(std::abs(t - 1.0), TimeTolerance(1.0));
}

TEST(BracketedRoot, SlopeFinderReturnsLoWhenItAlreadyHasTheFarSign) {
  const double t = FindSignChangeWithSlope([](double) { return std::pair(0.0, 1.0); }, 1.0, 2.0,
                                           0.0, 1.0, kTolerance);
  EXPECT_EQ(t, 1.0);
}

}  // namespace
// The Hermite guess is the root of the cubic through both ends' values and slopes: exact
// (to the cubic solve's 1e-15 of the bracket) when f is itself a cubic, and within the
// interpolant's error when it is not. sin on [3.0, 3.3]: |f - p| <= h^4 max|f''''| / 384 =
// 2.1e-5 and |f'| >= 0.98 there, so the guess is within 2.2e-5 of pi.
TEST(BracketedRoot, TheHermiteGuessIsTheRootOfTheInterpolatingCubic) {
  auto cubic = [](double t) { return (t - 0.3) * (t + 1.0) * (t - 2.0); };
  auto cubic_slope = [](double t) { return 3.0 * t * t - 2.6 * t - 1.7; };
  const double exact = HermiteRootGuess(0.0, 1.0, cubic(0.0), cubic_slope(0.0), cubic(1.0),
                                        cubic_slope(1.0));
  EXPECT_NEAR(exact, 0.3, 1e-14);
  const double h = 0.3;
  const double guess =
      HermiteRootGuess(3.0, 3.0 + h, std::sin(3.0), std::cos(3.0), std::sin(3.0 + h), std::cos(3.0 + h));
  EXPECT_NEAR(guess, std::numbers::pi, h * h * h * h / 384.0 / 0.98);
  // No sign change, no guess: the caller starts Newton from an end instead.
  EXPECT_TRUE(std::isnan(HermiteRootGuess(0.0, 1.0, 1.0, -1.0, 0.5, 1.0)));
}

}  // namespace gearrattle::core::internal
