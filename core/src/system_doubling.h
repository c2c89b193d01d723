// Internal: where a system's branch of period-2k orbits starts, at a period doubling of
// its period-k branch (system_continuation.cc reports it with the doubling's point).
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <vector>

#include "gearrattle/cancellation.h"
#include "gearrattle/system_continuation.h"

namespace gearrattle::core::internal {

// SystemShootingOptions' bound on the multiplicity.
inline constexpr int kMaxShootingMultiplicity = 64;

struct DoubledStart {
  std::vector<double> state;  // 2N: q then q', the strobe state of a period-2k orbit
  double value = 0.0;         // the parameter value it was found at
};

// A period-2k orbit next to the doubling of the period-k orbit z at parameter `lambda`
// of `spec` (its monodromy M, unscaled; `unit` the scale of each state entry), by
// shooting on either side of the doubling from z pushed along the eigenvector of the
// multiplier at -1 (the null vector of M + I in the scaled space). Accepted only near z
// (the doubled orbit grows from it) and of least period 2k (an orbit that Newton brings
// back to the period-k one is a fixed point of P^2k as well); nothing when none is found.
std::optional<DoubledStart> FindDoubledSystemOrbit(const SystemContinuationSpec& spec, int k,
                                                   const Eigen::MatrixXd& monodromy,
                                                   const Eigen::VectorXd& z, double lambda,
                                                   const Eigen::VectorXd& unit,
                                                   const CancellationToken* cancel);

}  // namespace gearrattle::core::internal
