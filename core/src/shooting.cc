#include "shooting.h"

#include <cmath>
#include <numeric>

namespace gearrattle::core::internal {
namespace {

// Halvings of a Newton step that does not reduce the residual before giving up: 2^-12 of
// a step is far inside the basin of any Newton iteration that will converge.
constexpr int kMaxBacktracks = 12;

// z - (M - I)^{-1} (P(z) - z): the Newton step for the fixed point, from the scaled
// monodromy (M = e^L m).
bool NewtonStep(const ScaledMatrix2& jacobian, const State& residual, State* step) {
  const double scale = std::exp(jacobian.log_scale);
  const double a = jacobian.m.a11 * scale - 1.0, b = jacobian.m.a12 * scale;
  const double c = jacobian.m.a21 * scale, d = jacobian.m.a22 * scale - 1.0;
  const double det = a * d - b * c;
  if (!(std::abs(det) > 0.0) || !std::isfinite(det)) return false;
  step->x_m = -(d * residual.x_m - b * residual.v_m_s) / det;
  step->v_m_s = -(-c * residual.x_m + a * residual.v_m_s) / det;
  return std::isfinite(step->x_m) && std::isfinite(step->v_m_s);
}

State Difference(const State& a, const State& b) { return {a.x_m - b.x_m, a.v_m_s - b.v_m_s}; }

}  // namespace

ShootingResult Shoot(StroboscopicMap* map, const State& guess, int k, int max_iterations,
                     double tolerance, const CancellationToken* cancel) {
  const Model& model = map->model();
  const ScaledNorm norm{model.half_backlash_m, model.NaturalFrequency()};
  ShootingResult out;
  State z = guess;
  StroboscopicMap::Image image;
  auto fail = [&](RunOutcome outcome) {
    out.outcome = outcome;
    out.message = map->failure();
    return out;
  };
  RunOutcome outcome = map->Apply(z, k, /*with_jacobian=*/true, &image, cancel);
  if (outcome != RunOutcome::kCompleted) return fail(outcome);
  State residual = Difference(image.state, z);
  double size = norm(residual);
  for (out.iterations = 0; size > tolerance && out.iterations < max_iterations; ++out.iterations) {
    State step;
    if (!NewtonStep(image.jacobian, residual, &step)) {
      out.message = "shooting: M - I is singular (a multiplier at 1: a fold?)";
      break;
    }
    double lambda = 1.0;
    bool reduced = false;
    for (int halving = 0; halving <= kMaxBacktracks && !reduced; ++halving, lambda *= 0.5) {
      const State trial{z.x_m + lambda * step.x_m, z.v_m_s + lambda * step.v_m_s};
      StroboscopicMap::Image trial_image;
      outcome = map->Apply(trial, k, /*with_jacobian=*/true, &trial_image, cancel);
      if (outcome != RunOutcome::kCompleted) return fail(outcome);
      const State trial_residual = Difference(trial_image.state, trial);
      if (norm(trial_residual) < size) {
        z = trial;
        image = trial_image;
        residual = trial_residual;
        size = norm(trial_residual);
        reduced = true;
      }
    }
    if (!reduced) {
      out.message = "shooting: no Newton step reduces the residual (" + std::to_string(size) +
                    " b): a non-smooth point, or too far from an orbit";
      break;
    }
  }
  out.state = z;
  out.residual = size;
  out.converged = size <= tolerance;
  if (!out.converged) {
    if (out.message.empty()) {
      out.message = "shooting: residual " + std::to_string(size) + " b after " +
                    std::to_string(out.iterations) + " Newton iterations";
    }
    return out;
  }
  // The smallest period that divides k at which the orbit already repeats.
  out.multiplicity = k;
  for (int j = 1; j < k; ++j) {
    if (k % j != 0) continue;
    StroboscopicMap::Image part;
    outcome = map->Apply(z, j, /*with_jacobian=*/false, &part, cancel);
    if (outcome != RunOutcome::kCompleted) return fail(outcome);
    if (norm(Difference(part.state, z)) <= 1e3 * tolerance) {
      out.multiplicity = j;
      break;
    }
  }
  State point = z;
  for (int n = 0; n < out.multiplicity; ++n) {
    StroboscopicMap::Image next;
    outcome = map->Apply(point, 1, /*with_jacobian=*/false, &next, cancel);
    if (outcome != RunOutcome::kCompleted) return fail(outcome);
    point = next.state;
    out.cycle.push_back(point);
  }
  out.cycle.back() = z;  // the cycle ends where it started, to the tolerance
  if (out.multiplicity == k) {
    out.monodromy = image.jacobian;
  } else {
    StroboscopicMap::Image cycle;
    outcome = map->Apply(z, out.multiplicity, /*with_jacobian=*/true, &cycle, cancel);
    if (outcome != RunOutcome::kCompleted) return fail(outcome);
    out.monodromy = cycle.jacobian;
  }
  return out;
}

}  // namespace gearrattle::core::internal
