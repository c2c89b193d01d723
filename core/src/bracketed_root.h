// A safeguarded root finder on a sign-changing bracket, used to locate region switches
// and turning points on the closed forms to a few ulps.
#pragma once

#include <cmath>
#include <limits>

namespace gearrattle::core::internal {

// Finds where f changes sign in [lo, hi], given f(lo) > 0 >= f(hi) or f(lo) < 0 <= f(hi)
// (f_lo and f_hi are those values). Returns the end of the final bracket on hi's side:
// the earliest point found at which f has reached the sign of f(hi). The bracket is
// shrunk until its width is at most `tolerance` (the caller passes a few ulps of the
// absolute time) by the Anderson-Bjorck variant of regula falsi, with bisection whenever
// that fails to halve the bracket within two steps.
template <typename F>
double FindSignChange(F&& f, double lo, double hi, double f_lo, double f_hi,
                      double tolerance) {
  const bool positive_first = f_lo > 0.0;
  auto crossed = [&](double value) { return positive_first ? value <= 0.0 : value >= 0.0; };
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

// A few ulps of a time value (never zero, so the loop above ends).
inline double TimeTolerance(double t) {
  return 4.0 * std::numeric_limits<double>::epsilon() * std::abs(t) +
         std::numeric_limits<double>::denorm_min();
}

}  // namespace gearrattle::core::internal
