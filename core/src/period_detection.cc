#include "period_detection.h"

#include <cmath>

namespace gearrattle::core::internal {

StrobeTest<State> GearPairStrobeTest(double x_tolerance, double v_tolerance,
                                     double natural_frequency) {
  StrobeTest<State> test;
  test.within = [x_tolerance, v_tolerance](const State& now, const State& before) {
    return std::abs(now.x_m - before.x_m) < x_tolerance &&
           std::abs(now.v_m_s - before.v_m_s) < v_tolerance;
  };
  // Distance of two strobe states with v measured in m (v / w_n).
  test.distance = [natural_frequency](const State& p, const State& q) {
    return std::max(std::abs(p.x_m - q.x_m), std::abs(p.v_m_s - q.v_m_s) / natural_frequency);
  };
  test.min_spread = x_tolerance;
  return test;
}

int DetectMultiplicity(const std::deque<State>& history, int max_multiplicity,
                       double x_tolerance, double v_tolerance, double natural_frequency) {
  const StrobeTest<State> test = GearPairStrobeTest(x_tolerance, v_tolerance, natural_frequency);
  const int k = DetectPeriod(history, max_multiplicity, test);
  return k > 0 ? TruePeriod(history, k, test) : 0;
}

}  // namespace gearrattle::core::internal
