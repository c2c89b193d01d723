// Internal: the period of a sequence of strobe points, shared by the steady state (which
// stops as soon as it is found) and the Lyapunov verdict (which asks it of the last
// points of a long run).
#pragma once

#include <deque>

#include "gearrattle/trajectory.h"

namespace gearrattle::core::internal {

// Smallest k <= max_multiplicity for which the last k strobe points each repeat the one k
// periods before (|dx| < x_tolerance, |dv| < v_tolerance); 0 when there is none. A
// period-k cycle (k > 1) must also be spread far more widely than it still moves from
// one cycle to the next, so that a period-1 orbit approached alternately (a multiplier
// near -1) is not taken for a period-2 one.
int DetectMultiplicity(const std::deque<State>& history, int max_multiplicity,
                       double x_tolerance, double v_tolerance, double natural_frequency);

}  // namespace gearrattle::core::internal
