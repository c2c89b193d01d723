#include "system_doubling.h"

#include <cmath>

#include "gearrattle/input_error.h"
#include "gearrattle/system.h"

namespace gearrattle::core::internal {
namespace {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

// The doubled orbit is sought at 1e-3 of the range past the doubling, from the orbit's
// state moved 1e-2 (in the scaled space) along the multiplier's eigenvector: the gear
// pair's offsets (branch_events.cc), where the doubled orbit's amplitude, growing like
// the square root of the distance, is about 3e-2 of the scale.
constexpr double kDoubledParameterOffset = 1e-3;
constexpr double kDoubledStateOffset = 1e-2;
// How far from the period-k orbit (scaled) the doubled one may be: 30 times the push.
constexpr double kDoubledReach = 30.0 * kDoubledStateOffset;

bool ValidAt(const SystemContinuationSpec& spec, double value) {
  try {
    ValidateSystem(SystemAt(spec.system, spec.parameter, value));
  } catch (const InvalidInputError&) {
    return false;
  }
  return true;
}

}  // namespace

std::optional<DoubledStart> FindDoubledSystemOrbit(const SystemContinuationSpec& spec, int k,
                                                   const Matrix& monodromy, const Vector& z,
                                                   double lambda, const Vector& unit,
                                                   const CancellationToken* cancel) {
  if (2 * k > kMaxShootingMultiplicity) return std::nullopt;  // shooting's own limit
  const Eigen::Index d = monodromy.rows();
  const Matrix scaled =
      unit.asDiagonal() * (monodromy + Matrix::Identity(d, d)) * unit.cwiseInverse().asDiagonal();
  const Eigen::JacobiSVD<Matrix> svd(scaled, Eigen::ComputeFullV);
  const Vector direction = svd.matrixV().col(d - 1).cwiseQuotient(unit);  // unit length, scaled
  const double range = std::abs(spec.stop - spec.start);
  const Eigen::Index n = d / 2;
  for (const double side : {1.0, -1.0}) {
    const double at = lambda + side * kDoubledParameterOffset * range;
    if (!ValidAt(spec, at)) continue;
    const SystemModel system = SystemAt(spec.system, spec.parameter, at);
    for (const double sign : {1.0, -1.0}) {
      const Vector guess = z + sign * kDoubledStateOffset * direction;
      SystemShootingOptions options;
      options.solver = spec.steady.solver;
      options.guess_q.assign(guess.data(), guess.data() + n);
      options.guess_v.assign(guess.data() + n, guess.data() + d);
      options.multiplicity = 2 * k;
      options.max_iterations = 40;
      const SystemSteadyResult shot = FindSystemPeriodicOrbit(system, options, cancel);
      // Of least period 2k: shooting reports the least divisor at which the orbit repeats,
      // so the period-k orbit that Newton may bring it back to is passed over.
      if (!shot.converged() || shot.multiplicity != 2 * k) continue;
      const Eigen::Map<const Vector> last(shot.strobe_states.back().data(), d);
      if (!((last - z).cwiseProduct(unit).lpNorm<Eigen::Infinity>() < kDoubledReach)) continue;
      return DoubledStart{shot.strobe_states.back(), at};
    }
  }
  return std::nullopt;
}

}  // namespace gearrattle::core::internal
