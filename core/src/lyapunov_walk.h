// Internal: the walk of a Lyapunov spectrum, written once for every engine (Benettin's
// method): a transient without tangents, then `periods` periods each carrying an
// orthonormal frame through the period's exact tangent map and re-orthonormalising it,
// the logarithms of the stretchings summed; the sums at the half are kept, so that each
// exponent's uncertainty is half the difference of its averages over the two halves.
//
// A walker is an engine's propagation and its frame. It provides:
//   Sums                          the summed stretchings (raw: the engine's exponents
//                                 are a linear map of them), copyable, with operator-
//   Advance(period, tangent, cancel)   one forcing period, with its tangent map if asked
//   Stretch(&sums)                the last period's map applied to the frame, its
//                                 stretchings added to sums
//   Remember(strobe)              the strobe state into the period detector's history
//                                 (and into the result's strobe points when `strobe`)
#pragma once

#include <cmath>
#include <cstdint>

#include "gearrattle/cancellation.h"
#include "gearrattle/simulate.h"

namespace gearrattle::core::internal {

struct LyapunovCounts {
  std::int64_t transient_periods = 0;
  int periods = 0;        // averaged, at least 2 (two halves)
  int strobe_points = 0;  // the last ones remembered as strobe points
};

// The sums over all the averaged periods and over their first half (periods / 2).
template <class Walker>
RunOutcome WalkLyapunov(Walker* walker, const LyapunovCounts& counts,
                        typename Walker::Sums* total, typename Walker::Sums* first_half,
                        const CancellationToken* cancel) {
  std::int64_t n = 0;
  for (; n < counts.transient_periods; ++n) {
    const RunOutcome outcome = walker->Advance(n, /*tangent=*/false, cancel);
    if (outcome != RunOutcome::kCompleted) return outcome;
  }
  const int half = counts.periods / 2;
  for (int i = 0; i < counts.periods; ++i, ++n) {
    const RunOutcome outcome = walker->Advance(n, /*tangent=*/true, cancel);
    if (outcome != RunOutcome::kCompleted) return outcome;
    walker->Stretch(total);
    if (i + 1 == half) *first_half = *total;
    walker->Remember(counts.periods - i <= counts.strobe_points);
  }
  return RunOutcome::kCompleted;
}

// The exponents from the sums (`exponents(sums, time)`, the engine's map), and each one's
// uncertainty: half the difference of the first half's and the rest's.
template <class Sums, class Exponents, class Out>
void SpreadExponents(const Sums& total, const Sums& first_half, int periods, double period,
                     const Exponents& exponents, Out* values, Out* uncertainty) {
  const int half = periods / 2;
  *values = exponents(total, periods * period);
  const Out early = exponents(first_half, half * period);
  const Out late = exponents(total - first_half, (periods - half) * period);
  *uncertainty = *values;
  for (std::size_t j = 0; j < static_cast<std::size_t>(values->size()); ++j) {
    (*uncertainty)[j] = 0.5 * std::abs(early[j] - late[j]);
  }
}

}  // namespace gearrattle::core::internal
