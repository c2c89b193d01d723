// Internal: the verdict on an attractor from its largest Lyapunov exponent, the same rule
// for the gear pair and for systems.
#pragma once

#include <algorithm>

#include "gearrattle/lyapunov.h"

namespace gearrattle::core::internal {

// A largest exponent within this many uncertainties of zero counts as zero...
inline constexpr double kUncertaintyFactor = 3.0;
// ... and so does one below this many e-foldings over the whole averaging time: on a
// torus the average of ln|stretch| converges to 0 only like (bounded fluctuation) / time,
// a few e-foldings at most, while chaos here stretches by ~0.1 or more per period.
inline constexpr double kZeroBandEFoldings = 10.0;

// Periodic when the strobe points repeat (multiplicity > 0); otherwise chaotic, quasi-
// periodic or not settled as the largest exponent (1/s) is above, within or below the
// zero band.
inline AttractorVerdict JudgeAttractor(int multiplicity, double largest, double uncertainty,
                                       int periods_averaged, double period) {
  if (multiplicity > 0) return AttractorVerdict::kPeriodic;
  const double zero_band =
      std::max(kUncertaintyFactor * uncertainty, kZeroBandEFoldings / (periods_averaged * period));
  if (largest > zero_band) return AttractorVerdict::kChaotic;
  if (largest >= -zero_band) return AttractorVerdict::kQuasiPeriodic;
  return AttractorVerdict::kNotSettled;
}

}  // namespace gearrattle::core::internal
