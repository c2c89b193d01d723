#include "period_detection.h"

#include <algorithm>
#include <cmath>

namespace gearrattle::core::internal {
namespace {

// A period-1 orbit that converges slowly with a multiplier near -1 (alternating
// approach, seen above resonance) satisfies the k = 2 test long before the k = 1 one:
// x_n - x_(n-2) shrinks by 1 - mu^2 while x_n - x_(n-1) stays ~2 e_n, so the "cycle"'s
// spread is only a few times its residual. A genuine cycle's spread stays while its
// residual vanishes. So k > 1 needs spread > 1000 x residual (x and v / w_n alike);
// otherwise iteration goes on, until k = 1 holds or the cycle is resolved.
constexpr double kDistinctCycleFactor = 1e3;

}  // namespace

int DetectMultiplicity(const std::deque<State>& history, int max_multiplicity,
                       double x_tolerance, double v_tolerance, double natural_frequency) {
  const int n = static_cast<int>(history.size());
  // Distance of two strobe states with v measured in m (v / w_n).
  auto distance = [&](const State& p, const State& q) {
    return std::max(std::abs(p.x_m - q.x_m), std::abs(p.v_m_s - q.v_m_s) / natural_frequency);
  };
  for (int k = 1; k <= max_multiplicity && 2 * k <= n; ++k) {
    bool repeats = true;
    double residual = 0.0;
    for (int j = 0; j < k && repeats; ++j) {
      const State& now = history[n - 1 - j];
      const State& before = history[n - 1 - j - k];
      repeats = std::abs(now.x_m - before.x_m) < x_tolerance &&
                std::abs(now.v_m_s - before.v_m_s) < v_tolerance;
      residual = std::max(residual, distance(now, before));
    }
    if (!repeats) continue;
    if (k == 1) return 1;
    double spread = 0.0;
    for (int j = 1; j < k; ++j) spread = std::max(spread, distance(history[n - 1 - j], history[n - 1]));
    if (spread > kDistinctCycleFactor * residual && spread >= x_tolerance) return k;
  }
  return 0;
}

}  // namespace gearrattle::core::internal
