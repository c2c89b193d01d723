// Internal: the period of a sequence of strobe points and the stroboscopic iteration that
// stops once it is found, written once for every engine (the gear pair's (x, v), a
// system's 2N-vector): the steady state of both and the Lyapunov verdict use them.
#pragma once

#include <algorithm>
#include <deque>
#include <functional>

#include "gearrattle/simulate.h"
#include "gearrattle/trajectory.h"

namespace gearrattle::core::internal {

// How strobe states are compared: `within` is the convergence test (each component
// within its tolerance), `distance` a norm of their difference in the units of the
// position tolerance, `min_spread` that tolerance.
template <typename State>
struct StrobeTest {
  std::function<bool(const State&, const State&)> within;
  std::function<double(const State&, const State&)> distance;
  double min_spread = 0.0;
};

// A period-1 orbit that converges slowly with a multiplier near -1 (alternating
// approach, seen above resonance) satisfies the k = 2 test long before the k = 1 one:
// x_n - x_(n-2) shrinks by 1 - mu^2 while x_n - x_(n-1) stays ~2 e_n, so the "cycle"'s
// spread is only a few times its residual. A genuine cycle's spread stays while its
// residual vanishes. So k > 1 needs spread > 1000 x residual; otherwise iteration goes
// on, until k = 1 holds or the cycle is resolved.
inline constexpr double kDistinctCycleFactor = 1e3;

// Smallest k <= max_multiplicity for which the last k strobe points each repeat the one k
// periods before; 0 when there is none. A period-k cycle (k > 1) must also be spread far
// more widely than it still moves from one cycle to the next (kDistinctCycleFactor).
template <typename State>
int DetectPeriod(const std::deque<State>& history, int max_multiplicity,
                 const StrobeTest<State>& test) {
  const int n = static_cast<int>(history.size());
  for (int k = 1; k <= max_multiplicity && 2 * k <= n; ++k) {
    bool repeats = true;
    double residual = 0.0;
    for (int j = 0; j < k && repeats; ++j) {
      const State& now = history[n - 1 - j];
      const State& before = history[n - 1 - j - k];
      repeats = test.within(now, before);
      residual = std::max(residual, test.distance(now, before));
    }
    if (!repeats) continue;
    if (k == 1) return 1;
    double spread = 0.0;
    for (int j = 1; j < k; ++j) {
      spread = std::max(spread, test.distance(history[n - 1 - j], history[n - 1]));
    }
    if (spread > kDistinctCycleFactor * residual && spread >= test.min_spread) return k;
  }
  return 0;
}

// The true period behind a detected period k: the smallest divisor d of k whose points d
// periods apart are already far closer to each other than the k-cycle is spread (by
// kDistinctCycleFactor, the test that separates a 2-cycle from a slow period-1 approach),
// else k. Seen: a period-2 orbit approached with a slowly decaying negative multiplier
// (-0.68) passes x_n = x_(n-4) before x_n = x_(n-2), with both solvers (at the exact
// solver's tolerance of 1e-17 m the 2-period test may never pass: its rounding floor);
// the orbit is period 2. Its points d periods apart are then within a few tolerances of
// each other: the multiplier that lets the k test pass first bounds their ratio.
template <typename State>
int TruePeriod(const std::deque<State>& history, int k, const StrobeTest<State>& test) {
  const int n = static_cast<int>(history.size());
  if (k < 2 || n < 2 * k) return k;
  double spread = 0.0;
  for (int j = 1; j < k; ++j) spread = std::max(spread, test.distance(history[n - 1 - j], history[n - 1]));
  for (int d = 1; d < k; ++d) {
    if (k % d != 0) continue;
    double residual = 0.0;
    for (int j = 0; j < k; ++j) {
      residual = std::max(residual, test.distance(history[n - 1 - j], history[n - 1 - j - d]));
    }
    if (kDistinctCycleFactor * residual < spread) return d;
  }
  return k;
}

// The stroboscopic iteration: x_0 = initial, x_(n+1) = P(x_n) by `advance(n, &x, &restart)`
// (a RunOutcome), until the last strobe points repeat with a period k <= max_multiplicity
// (reported as its TruePeriod), or max_periods. An advance that puts x somewhere other
// than P(x) (a Newton step) sets `restart`: the points before it say nothing of the new
// sequence's period, and the history starts again from x.
template <typename State>
struct StrobeIteration {
  RunOutcome outcome = RunOutcome::kCompleted;
  int periods = 0;       // n reached
  int multiplicity = 0;  // k, 0 when none was found
  std::deque<State> history;  // the last 2 max_multiplicity strobe points, the last x_n
};

template <typename State, typename Advance>
StrobeIteration<State> IterateStrobes(const State& initial, int max_periods, int max_multiplicity,
                                      const StrobeTest<State>& test, Advance&& advance) {
  StrobeIteration<State> it;
  it.history.push_back(initial);
  const std::size_t history_size = 2 * static_cast<std::size_t>(max_multiplicity);
  State state = initial;
  while (it.periods < max_periods) {
    bool restart = false;
    it.outcome = advance(it.periods, &state, &restart);
    if (it.outcome != RunOutcome::kCompleted) return it;
    ++it.periods;
    if (restart) it.history.clear();
    it.history.push_back(state);
    if (it.history.size() > history_size) it.history.pop_front();
    if (it.periods < 2) continue;
    const int k = DetectPeriod(it.history, max_multiplicity, test);
    if (k == 0) continue;
    it.multiplicity = TruePeriod(it.history, k, test);
    return it;
  }
  return it;
}

// The gear pair's test: |dx| < x_tolerance, |dv| < v_tolerance, distances with v / w_n.
StrobeTest<State> GearPairStrobeTest(double x_tolerance, double v_tolerance,
                                     double natural_frequency);

// DetectPeriod with the gear pair's test, reported as its TruePeriod.
int DetectMultiplicity(const std::deque<State>& history, int max_multiplicity,
                       double x_tolerance, double v_tolerance, double natural_frequency);

}  // namespace gearrattle::core::internal
