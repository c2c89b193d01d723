// Internal: where the excitation and its first two derivatives change sign over one
// forcing period, for a force with engine-order harmonics (the free-flight cuts of the
// exact solver, exact_propagator.cc). For the paper's single harmonic they are known in
// closed form; a trigonometric polynomial's are isolated here with certified bounds.
#pragma once

#include <vector>

#include "gearrattle/model.h"

namespace gearrattle::core::internal {

// d^n F / dt^n at tau (n >= 0): F_m (n = 0 only) + sum over all harmonics, the paper's
// j = 1 term included, of F_j (j w)^n sin(j w tau + phi_j + n pi / 2).
double ForceDerivative(const Model& model, int n, double tau);

// The times tau in [0, T) at which F, F' or F'' changes sign, ascending, without
// repeats. Every sign change is found: each cell of a grid is either proven free of one
// (its end values exceed what the curvature bound allows the function to dip), or
// proven to hold exactly one (the next derivative keeps its sign there), or halved; the
// root of a one-change cell is then located to a few ulps.
std::vector<double> ForceSignChanges(const Model& model);

}  // namespace gearrattle::core::internal
