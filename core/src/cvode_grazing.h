// Internal: the region logic of the CVODE propagator, free of SUNDIALS: which root
// function is which, what a crossing switches to, and the check for near-grazing
// crossings that CVODE's root finder cannot see.
//
// CVODE's root finder tests the signs of the root functions at the ends of each step, so
// a turning point that pokes just past a boundary inside one step (a double root) goes
// unseen, and the step can be long: in free flight under non-linear damping x'' = F / m
// is smooth at the forcing frequency and CVODE's steps grow to 0.2-0.4 ms, long enough
// to step over a contact that reaches 1 % of b past the boundary. After every step the
// dense output is therefore checked for a turning point of x beyond the boundary it
// approaches (the same idea as the exact solver's cut at every zero of v).
#pragma once

#include <array>
#include <cmath>
#include <optional>

#include "bracketed_root.h"
#include "gearrattle/types.h"

namespace gearrattle::core::internal {

// Root functions: the two boundaries always, the extrema of x, v and a on request.
inline constexpr int kUpperBoundaryRoot = 0;  // x - b
inline constexpr int kLowerBoundaryRoot = 1;  // x + b
inline constexpr int kVelocityRoot = 2;       // v    -> extremum of x
inline constexpr int kAccelerationRoot = 3;   // a    -> extremum of v
inline constexpr int kJerkRoot = 4;           // jerk -> extremum of a
inline constexpr int kBoundaryRootCount = 2;
inline constexpr int kAllRootCount = 5;

// The grazing check skips a step whose turning point cannot reach the boundary: with
// v monotone through the turning point (a keeps its sign there), the distance covered
// from either end of the step to the turning point is at most |v_end| h. The factor 2
// allows for a v that is not quite monotone over a long step.
inline constexpr double kGrazingMargin = 2.0;

// A point of the motion inside the current period.
struct CvodePoint {
  double tau = 0.0;
  double x = 0.0;
  double v = 0.0;
};

// A region switch located inside the last step.
struct CvodeSwitch {
  CvodePoint at;  // x not yet snapped
  Region next = Region::kFreeFlight;
  int boundary_side = 0;  // +1: x = +b, -1: x = -b
};

// The region entered when x crosses boundary `root` (kUpperBoundaryRoot: +b,
// kLowerBoundaryRoot: -b) in `direction` (+1: x increasing) from `region`; `region`
// itself when the crossing is not a switch (x + b while in driving contact, say).
inline Region RegionAfterCrossing(Region region, int root, int direction) {
  switch (region) {
    case Region::kFreeFlight:
      if (root == kUpperBoundaryRoot && direction > 0) return Region::kDrivingContact;
      if (root == kLowerBoundaryRoot && direction < 0) return Region::kDrivenContact;
      return region;
    case Region::kDrivingContact:
      return (root == kUpperBoundaryRoot && direction < 0) ? Region::kFreeFlight : region;
    case Region::kDrivenContact:
      return (root == kLowerBoundaryRoot && direction > 0) ? Region::kFreeFlight : region;
  }
  return region;
}

// A boundary the motion can cross from its region: x = boundary, approached from the
// side given by `direction` (+1: from below, x increasing; -1: from above).
struct Approach {
  double boundary = 0.0;
  int direction = 0;
  int root = 0;
};

inline int Approaches(Region region, double b, std::array<Approach, 2>* approaches) {
  switch (region) {
    case Region::kFreeFlight:
      (*approaches)[0] = {b, +1, kUpperBoundaryRoot};
      (*approaches)[1] = {-b, -1, kLowerBoundaryRoot};
      return 2;
    case Region::kDrivingContact:
      (*approaches)[0] = {b, -1, kUpperBoundaryRoot};
      return 1;
    case Region::kDrivenContact:
      (*approaches)[0] = {-b, +1, kLowerBoundaryRoot};
      return 1;
  }
  return 0;
}

// A crossing inside [from, to] (one step, or part of one) that a sign test cannot see: a
// turning point of x beyond the boundary it approaches. interpolate(tau, &point) reads
// the dense output (false on a failure, which this returns). The earliest such crossing
// goes into *found.
template <typename Interpolate>
bool FindGrazingCrossing(Region region, double b, const CvodePoint& from, const CvodePoint& to,
                         Interpolate&& interpolate, std::optional<CvodeSwitch>* found) {
  found->reset();
  const double h = to.tau - from.tau;
  if (!(h > 0.0)) return true;
  std::array<Approach, 2> approaches;
  const int count = Approaches(region, b, &approaches);
  for (int i = 0; i < count; ++i) {
    const Approach& approach = approaches[i];
    const int d = approach.direction;
    // Distance still to go before the crossing; positive on the region's side.
    auto distance = [&](double x) { return d * (approach.boundary - x); };
    const double distance_from = distance(from.x);
    const double distance_to = distance(to.x);
    // A turning point towards the boundary: moving towards it at the start, away (or
    // at rest) at the end. A step that ends beyond the boundary is CVODE's own root.
    if (!(d * from.v > 0.0 && d * to.v <= 0.0)) continue;
    if (!(distance_from > 0.0 && distance_to > 0.0)) continue;
    if (distance_from > kGrazingMargin * std::abs(from.v) * h ||
        distance_to > kGrazingMargin * std::abs(to.v) * h) {
      continue;
    }
    bool ok = true;
    auto velocity_at = [&](double tau) {
      CvodePoint p;
      ok = ok && interpolate(tau, &p);
      return p.v;
    };
    const double tau_turn =
        FindSignChange(velocity_at, from.tau, to.tau, from.v, to.v, TimeTolerance(to.tau));
    CvodePoint turn;
    if (!ok || !interpolate(tau_turn, &turn)) return false;
    const double distance_turn = distance(turn.x);
    if (!(distance_turn < 0.0)) continue;  // the turning point stays on this side
    auto distance_at = [&](double tau) {
      CvodePoint p;
      ok = ok && interpolate(tau, &p);
      return distance(p.x);
    };
    const double tau_cross = FindSignChange(distance_at, from.tau, tau_turn, distance_from,
                                            distance_turn, TimeTolerance(tau_turn));
    CvodeSwitch crossing;
    if (!ok || !interpolate(tau_cross, &crossing.at)) return false;
    // Crossing the boundary in the direction of approach: x increasing when d = +1.
    crossing.next = RegionAfterCrossing(region, approach.root, d);
    crossing.boundary_side = approach.root == kUpperBoundaryRoot ? +1 : -1;
    if (!found->has_value() || crossing.at.tau < (*found)->at.tau) *found = crossing;
  }
  return true;
}

}  // namespace gearrattle::core::internal
