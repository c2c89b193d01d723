// Floquet analysis of a periodic orbit: the multipliers of its monodromy (the Jacobian of
// the k-period stroboscopic map, exact: the product of the arcs' state-transition
// matrices and the saltation matrices at the switches), and what they say about it.
#pragma once

#include <array>
#include <limits>

namespace gearrattle::core {

struct FloquetMultiplier {
  double re = 0.0;
  double im = 0.0;
  // ln |mu|, finite where |mu| itself underflows (a long orbit with much contact has
  // multipliers far below 1e-308).
  double log_modulus = -std::numeric_limits<double>::infinity();
};

struct FloquetAnalysis {
  bool computed = false;
  // The two multipliers, largest modulus first; a complex pair with +im first.
  std::array<FloquetMultiplier, 2> multipliers;
  double log_determinant = 0.0;  // ln det M (the sum of the log moduli)
  // Asymptotically stable: both |mu| < 1.
  bool stable = false;
  // The orbit comes within kGrazingTolerance b of changing its sequence of arcs (a
  // turning point of x that almost reaches, or almost leaves, a contact): the map is
  // not differentiable there, and the monodromy is that of one side.
  bool grazing = false;
  // The monodromy M = e^monodromy_log_scale * monodromy (row major), for callers that
  // need more than its eigenvalues (continuation, finite-difference checks).
  std::array<double, 4> monodromy{1.0, 0.0, 0.0, 1.0};
  double monodromy_log_scale = 0.0;
};

// Relative to b: how close to a change of the arc sequence counts as grazing. Far below
// any physical distance (b 1e-9 is 50 fm at the defaults), and far above the rounding of
// the switch search (a few ulps of time, ~1e-20 m of x).
inline constexpr double kGrazingTolerance = 1e-9;

}  // namespace gearrattle::core
