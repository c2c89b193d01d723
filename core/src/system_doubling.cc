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

// Whether the states of consecutive periods (2k of them) repeat with no proper divisor j
// of 2k: state 2k-1 differs from state 2k-1-j by more than 1e-6 of the scale.
bool LeastPeriodIs(const std::vector<std::vector<double>>& states, const Vector& unit) {
  const int period = static_cast<int>(states.size());
  const Eigen::Index d = unit.size();
  const Eigen::Map<const Vector> last(states.back().data(), d);
  for (int j = 1; j < period; ++j) {
    if (period % j != 0) continue;
    const Eigen::Map<const Vector> earlier(states[static_cast<std::size_t>(period - 1 - j)].data(), d);
    if (!((last - earlier).cwiseProduct(unit).lpNorm<Eigen::Infinity>() > 1e-6)) return false;
  }
  return true;
}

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
      if (!shot.converged() || static_cast<int>(shot.strobe_states.size()) != 2 * k) continue;
      const Eigen::Map<const Vector> last(shot.strobe_states.back().data(), d);
      if (!((last - z).cwiseProduct(unit).lpNorm<Eigen::Infinity>() < kDoubledReach)) continue;
      if (!LeastPeriodIs(shot.strobe_states, unit)) continue;
      return DoubledStart{shot.strobe_states.back(), at};
    }
  }
  return std::nullopt;
}

}  // namespace gearrattle::core::internal
