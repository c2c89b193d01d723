// Internal: Newton's method on G(z) = P^k(z) - z, shared by FindPeriodicOrbit and the
// continuation corrector's fixed-parameter solves.
#pragma once

#include <string>
#include <vector>

#include "stroboscopic_map.h"

namespace gearrattle::core::internal {

// Residuals and steps are measured in units of b (x) and b w_n (v).
struct ScaledNorm {
  double b = 1.0;
  double wn = 1.0;
  double operator()(const State& d) const {
    return std::max(std::abs(d.x_m) / b, std::abs(d.v_m_s) / (b * wn));
  }
};

struct ShootingResult {
  RunOutcome outcome = RunOutcome::kCompleted;  // of the map evaluations
  bool converged = false;
  State state;              // the strobe point found
  int multiplicity = 0;     // the smallest j | k with P^j(z) = z within tolerance
  std::vector<State> cycle; // P(z), ..., P^j(z) (= z)
  ScaledMatrix2 monodromy;  // of the j periods at z
  int iterations = 0;
  double residual = 0.0;    // scaled |P^k(z) - z| at the end
  std::string message;
};

// Newton with backtracking (the step is halved while it does not reduce the residual).
ShootingResult Shoot(StroboscopicMap* map, const State& guess, int k, int max_iterations,
                     double tolerance, const CancellationToken* cancel);

}  // namespace gearrattle::core::internal
