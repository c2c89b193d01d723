// A safeguarded root finder on a sign-changing bracket, used to locate region switches
// and turning points on the closed forms to a few ulps.
#pragma once

#include <cmath>
#include <limits>

namespace gearrattle::core::internal {

// Whether a value has reached the sign f takes at the far end of a bracket.
struct ReachedSignOfHi {
  bool positive_first;  // f(lo) > 0
  bool operator()(double value) const { return positive_first ? value <= 0.0 : value >= 0.0; }
};

// Finds where f changes sign in [lo, hi], given f(lo) > 0 >= f(hi) or f(lo) < 0 <= f(hi)
// (f_lo and f_hi are those values). Returns the end of the final bracket on hi's side:
// the earliest point found at which f has reached the sign of f(hi). The bracket is
// shrunk until its width is at most `tolerance` (the caller passes a few ulps of the
// absolute time) by the Anderson-Bjorck variant of regula falsi, with bisection whenever
// that fails to halve the bracket within two steps.
template <typename F>
double FindSignChange(F&& f, double lo, double hi, double f_lo, double f_hi,
                      double tolerance) {
  const ReachedSignOfHi crossed{f_lo > 0.0};
  if (crossed(f_lo)) return lo;
  int slow_steps = 0;
  for (int iteration = 0; iteration < 200 && hi - lo > tolerance; ++iteration) {
    const double width = hi - lo;
    double candidate = hi - f_hi * (hi - lo) / (f_hi - f_lo);
    if (slow_steps >= 2 || !(candidate > lo && candidate < hi)) {
      candidate = lo + 0.5 * (hi - lo);
      slow_steps = 0;
    }
    if (!(candidate > lo && candidate < hi)) break;  // bracket at adjacent doubles
    const double value = f(candidate);
    if (value == 0.0) return candidate;
    if (crossed(value)) {
      // The root is in [lo, candidate]; keep lo, scale its value (Anderson-Bjorck).
      const double m = 1.0 - value / f_hi;
      f_lo *= (m > 0.0) ? m : 0.5;
      hi = candidate;
      f_hi = value;
    } else {
      const double m = 1.0 - value / f_lo;
      f_hi *= (m > 0.0) ? m : 0.5;
      lo = candidate;
      f_lo = value;
    }
    slow_steps = (hi - lo > 0.5 * width) ? slow_steps + 1 : 0;
  }
  return hi;
}

// The same contract as FindSignChange (f_hi is not needed: the sign of f_lo tells the
// direction), for an f whose slope comes with its value:
// fd(t) returns {f(t), f'(t)} (the closed forms give x, v, a and jerk, so every function
// searched has its derivative at no extra cost). Steps are Newton's from the latest point,
// pushed tolerance / 2 past the predicted root so that, once the prediction is good, the
// point lands on the far side and closes the bracket instead of creeping up on the root
// from one side. Any step that leaves the bracket, or fails to halve the step before the
// last, is replaced by bisection; the bracket always holds a sign change, so what is found is what
// FindSignChange would find, in about half the evaluations.
// The same from a given first point of [lo, hi] (its value and slope): the search's
// Newton steps start there instead of at lo, which pays where lo sits at a turning point
// of f (zero slope: every step from it would be refused for bisection) and the far end
// is close to the root.
template <typename FD>
double FindSignChangeWithSlopeFrom(FD&& fd, double lo, double hi, double f_lo, double point,
                                   double value, double slope, double tolerance) {
  const ReachedSignOfHi crossed{f_lo > 0.0};
  if (crossed(f_lo)) return lo;
  // As in rtsafe: a Newton step is taken only while steps at least halve, step after step
  // (Newton converging from one side never halves the bracket, so that is not the test).
  double step_before = hi - lo, last_step = hi - lo;
  for (int iteration = 0; iteration < 200 && hi - lo > tolerance; ++iteration) {
    double candidate = lo + 0.5 * (hi - lo);
    double step = candidate - point;
    if (slope != 0.0) {
      const double newton_step = -value / slope;
      const double newton = point + newton_step + std::copysign(0.5 * tolerance, newton_step);
      if (newton > lo && newton < hi && std::abs(newton_step) <= 0.5 * std::abs(step_before)) {
        candidate = newton;
        step = newton_step;
      }
    }
    step_before = last_step;
    last_step = step;
    if (!(candidate > lo && candidate < hi)) break;  // bracket at adjacent doubles
    const auto [f, df] = fd(candidate);
    if (f == 0.0) return candidate;
    if (crossed(f)) {
      hi = candidate;
    } else {
      lo = candidate;
    }
    point = candidate;
    value = f;
    slope = df;
  }
  return hi;
}

template <typename FD>
double FindSignChangeWithSlope(FD&& fd, double lo, double hi, double f_lo, double slope_lo,
                               double tolerance) {
  return FindSignChangeWithSlopeFrom(fd, lo, hi, f_lo, lo, f_lo, slope_lo, tolerance);
}

// A few ulps of a time value (never zero, so the loop above ends).
inline double TimeTolerance(double t) {
  return 4.0 * std::numeric_limits<double>::epsilon() * std::abs(t) +
         std::numeric_limits<double>::denorm_min();
}

}  // namespace gearrattle::core::internal
