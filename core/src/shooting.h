// Internal: Newton's method on G(z) = P^k(z) - z with backtracking, written once for
// every engine: FindPeriodicOrbit and FindSystemPeriodicOrbit, and the start of a doubled
// branch at a period doubling, shoot with it. The period reported is the smallest divisor
// j of k at which the orbit found already repeats.
//
// A map is an engine's k-period strobe map. It provides:
//   State, Jacobian; Image {state, jacobian}
//   Apply(z, k, with_jacobian, &image, cancel)   P^k(z) and its monodromy when asked
//   NewtonStep(jacobian, residual) -> optional<State>   -(M - I)^-1 residual
//   Norm(difference)              the scaled size of a state difference
//   Moved(z, lambda, step)        z + lambda step
//   failure()                     why Apply failed
//   kUnit                         what Norm measures in, for messages
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "gearrattle/cancellation.h"
#include "gearrattle/simulate.h"

namespace gearrattle::core::internal {

template <class Map>
struct ShootingResult {
  RunOutcome outcome = RunOutcome::kCompleted;  // of the map evaluations
  bool converged = false;
  typename Map::State state{};               // the strobe point found
  int multiplicity = 0;                      // the smallest j | k with P^j(z) = z
  std::vector<typename Map::State> cycle;    // P(z), ..., P^j(z) (= z)
  typename Map::Jacobian monodromy{};        // of the j periods at z
  int iterations = 0;
  double residual = 0.0;  // scaled |P^k(z) - z| at the end
  std::string message;
};

// Halvings of a Newton step that does not reduce the residual before giving up: 2^-12 of
// a step is far inside the basin of any Newton iteration that will converge.
inline constexpr int kMaxShootingBacktracks = 12;

// How a Newton step is taken.
enum class NewtonSteps {
  // Halved while it does not reduce the residual's (max) norm; shooting stops when no
  // halving does (the gear pair's rule, which its pinned results keep).
  kBacktracking,
  // Whole, as plain Newton (a system's rule, as its shooting always was): next to a
  // period doubling the descent of the norm leads back to the period-k orbit, while plain
  // Newton from the pushed guess reaches the period-2k one (NLvib's first doubling).
  kWhole,
};

// Newton's method, its steps as `steps` says; converged when the scaled residual is at
// most `tolerance`, and then the least period is the first divisor j of k with
// |P^j(z) - z| <= 1e3 tolerance.
template <class Map>
ShootingResult<Map> Shoot(Map* map, const typename Map::State& guess, int k, int max_iterations,
                          double tolerance, const CancellationToken* cancel,
                          NewtonSteps steps = NewtonSteps::kBacktracking) {
  using State = typename Map::State;
  using Image = typename Map::Image;
  ShootingResult<Map> out;
  State z = guess;
  Image image;
  auto fail = [&](RunOutcome outcome) {
    out.outcome = outcome;
    out.message = map->failure();
    return out;
  };
  RunOutcome outcome = map->Apply(z, k, /*with_jacobian=*/true, &image, cancel);
  if (outcome != RunOutcome::kCompleted) return fail(outcome);
  State residual = map->Difference(image.state, z);
  double size = map->Norm(residual);
  for (out.iterations = 0; size > tolerance && out.iterations < max_iterations; ++out.iterations) {
    const std::optional<State> step = map->NewtonStep(image.jacobian, residual);
    if (!step) {
      out.message = "shooting: M - I is singular (a multiplier at 1: a fold?)";
      break;
    }
    // Whole steps: the first trial is taken whatever its residual (a non-finite one
    // stops the iteration below).
    const bool whole = steps == NewtonSteps::kWhole;
    double lambda = 1.0;
    bool taken = false;
    for (int halving = 0; halving <= (whole ? 0 : kMaxShootingBacktracks) && !taken;
         ++halving, lambda *= 0.5) {
      const State trial = map->Moved(z, lambda, *step);
      Image trial_image;
      outcome = map->Apply(trial, k, /*with_jacobian=*/true, &trial_image, cancel);
      if (outcome != RunOutcome::kCompleted) return fail(outcome);
      const State trial_residual = map->Difference(trial_image.state, trial);
      const double trial_size = map->Norm(trial_residual);
      if (trial_size < size || (whole && std::isfinite(trial_size))) {
        z = trial;
        image = trial_image;
        residual = trial_residual;
        size = trial_size;
        taken = true;
      }
    }
    if (!taken && whole) {
      out.message = "shooting: Newton's iteration left the finite numbers";
      break;
    }
    if (!taken) {
      out.message = "shooting: no Newton step reduces the residual (" + std::to_string(size) +
                    " " + Map::kUnit + "): a non-smooth point, or too far from an orbit";
      break;
    }
  }
  out.state = z;
  out.residual = size;
  out.converged = size <= tolerance;
  if (!out.converged) {
    if (out.message.empty()) {
      out.message = "shooting: residual " + std::to_string(size) + " " + Map::kUnit + " after " +
                    std::to_string(out.iterations) + " Newton iterations";
    }
    return out;
  }
  out.multiplicity = k;
  for (int j = 1; j < k; ++j) {
    if (k % j != 0) continue;
    Image part;
    outcome = map->Apply(z, j, /*with_jacobian=*/false, &part, cancel);
    if (outcome != RunOutcome::kCompleted) return fail(outcome);
    if (map->Norm(map->Difference(part.state, z)) <= 1e3 * tolerance) {
      out.multiplicity = j;
      break;
    }
  }
  State point = z;
  for (int n = 0; n < out.multiplicity; ++n) {
    Image next;
    outcome = map->Apply(point, 1, /*with_jacobian=*/false, &next, cancel);
    if (outcome != RunOutcome::kCompleted) return fail(outcome);
    point = next.state;
    out.cycle.push_back(point);
  }
  out.cycle.back() = z;  // the cycle ends where it started, to the tolerance
  if (out.multiplicity == k) {
    out.monodromy = image.jacobian;
  } else {
    Image cycle;
    outcome = map->Apply(z, out.multiplicity, /*with_jacobian=*/true, &cycle, cancel);
    if (outcome != RunOutcome::kCompleted) return fail(outcome);
    out.monodromy = cycle.jacobian;
  }
  return out;
}

}  // namespace gearrattle::core::internal
