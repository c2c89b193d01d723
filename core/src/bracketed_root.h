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

// The same from a first guess strictly inside (lo, hi) (HermiteRootGuess below): the
// guess is evaluated, the bracket closes onto the side of it that holds the sign change,
// and the Newton steps start there.
template <typename FD>
double FindSignChangeWithSlopeFromGuess(FD&& fd, double lo, double hi, double f_lo, double guess,
                                        double tolerance) {
  const auto [value, slope] = fd(guess);
  if (value == 0.0) return guess;
  if (ReachedSignOfHi{f_lo > 0.0}(value)) {
    hi = guess;
  } else {
    lo = guess;
    f_lo = value;
  }
  return FindSignChangeWithSlopeFrom(fd, lo, hi, f_lo, guess, value, slope, tolerance);
}

// A first guess at the sign change of f in [lo, hi] from the values and slopes at both
// ends: the root of the cubic Hermite interpolant there, found on the cubic alone
// (safeguarded Newton on [0, 1], no evaluation of f). The interpolant is within
// h^4 max|f''''| / 384 of f, so on the short pieces of a scan the guess is good to many
// digits where a Newton step from one end gains only a square. Needs f_lo and f_hi of
// opposite signs; returns a point strictly inside (lo, hi), or NaN when there is none.
inline double HermiteRootGuess(double lo, double hi, double f_lo, double d_lo, double f_hi,
                               double d_hi) {
  const double h = hi - lo;
  // Opposite signs by their signs, not their product (which underflows for tiny values).
  const bool opposite = (f_lo > 0.0 && f_hi < 0.0) || (f_lo < 0.0 && f_hi > 0.0);
  if (!(h > 0.0) || !opposite) return std::numeric_limits<double>::quiet_NaN();
  // p(t) = f_lo + b t + c t^2 + d t^3 on t in [0, 1].
  const double b = h * d_lo;
  const double c = 3.0 * (f_hi - f_lo) - 2.0 * h * d_lo - h * d_hi;
  const double d = 2.0 * (f_lo - f_hi) + h * d_lo + h * d_hi;
  const bool positive_first = f_lo > 0.0;
  double t_lo = 0.0, t_hi = 1.0;
  double t = f_lo / (f_lo - f_hi);  // the secant's root, inside (0, 1)
  for (int iteration = 0; iteration < 12; ++iteration) {
    const double p = f_lo + t * (b + t * (c + t * d));
    if (p == 0.0) break;
    ((p > 0.0) == positive_first ? t_lo : t_hi) = t;
    const double dp = b + t * (2.0 * c + t * 3.0 * d);
    double next = dp != 0.0 ? t - p / dp : 0.5 * (t_lo + t_hi);
    if (!(next > t_lo && next < t_hi)) next = 0.5 * (t_lo + t_hi);
    if (std::abs(next - t) <= 1e-15) {
      t = next;
      break;
    }
    t = next;
  }
  const double guess = lo + t * h;
  return guess > lo && guess < hi ? guess : std::numeric_limits<double>::quiet_NaN();
}

// A few ulps of a time value (never zero, so the loop above ends).
inline double TimeTolerance(double t) {
  return 4.0 * std::numeric_limits<double>::epsilon() * std::abs(t) +
         std::numeric_limits<double>::denorm_min();
}

}  // namespace gearrattle::core::internal
