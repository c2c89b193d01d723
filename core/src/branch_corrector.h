// Internal: the pseudo-arclength corrector of every branch, whatever the engine: Newton's
// method on [F(y) = 0, t . (y - prediction) = 0], y = (scaled strobe state, scaled
// parameter) of 2N + 1 entries. The engine supplies F and its Jacobian through its
// problem's Linearize (branch_tracer.h lists what a problem provides); the iteration, its
// stopping rule and its failures are written here once.
#pragma once

#include <Eigen/Dense>

#include <limits>
#include <optional>

#include "gearrattle/cancellation.h"
#include "gearrattle/simulate.h"

namespace gearrattle::core::internal {

struct CorrectorSettings {
  int max_iterations = 8;            // Newton steps before the point is declared failed
  double residual_tolerance = 1e-11;  // |F|_inf, scaled
  // |the last Newton step|_inf, scaled; infinity: one step taken is enough.
  double step_tolerance = 1e-10;
};

// A corrected point of the branch, with the linearization there.
template <class Problem>
struct CorrectedPoint {
  typename Problem::Vector y;
  typename Problem::Linearization linearization;
  int iterations = 0;
};

// Newton from `prediction` on the hyperplane through it normal to `tangent`. The point
// once |F| is below the residual tolerance and the last step below the step tolerance,
// or nullopt: a map failed (`outcome` says how), the iteration produced a non-finite
// number, or it did not converge within the settings' steps.
template <class Problem>
std::optional<CorrectedPoint<Problem>> CorrectOnBranch(Problem* problem,
                                                       const typename Problem::Vector& prediction,
                                                       const typename Problem::Vector& tangent,
                                                       const CorrectorSettings& settings,
                                                       const CancellationToken* cancel,
                                                       RunOutcome* outcome) {
  using Vector = typename Problem::Vector;
  constexpr int kRows = Vector::RowsAtCompileTime;
  using Square = Eigen::Matrix<double, kRows, kRows>;
  const Eigen::Index rows = prediction.size();
  const Eigen::Index d = rows - 1;
  CorrectedPoint<Problem> out;
  out.y = prediction;
  double last_step = std::numeric_limits<double>::infinity();
  for (out.iterations = 0; out.iterations <= settings.max_iterations; ++out.iterations) {
    *outcome = problem->Linearize(out.y, &out.linearization, cancel);
    if (*outcome != RunOutcome::kCompleted) return std::nullopt;
    const auto& residual = out.linearization.residual;
    if (!residual.allFinite()) return std::nullopt;
    if (residual.template lpNorm<Eigen::Infinity>() < settings.residual_tolerance &&
        last_step < settings.step_tolerance) {
      return out;
    }
    if (out.iterations == settings.max_iterations) break;
    Square system(rows, rows);
    system.topRows(d) = out.linearization.jacobian;
    system.row(d) = tangent.transpose();
    Vector right(rows);
    right << -residual, -tangent.dot(out.y - prediction);
    const Vector step = system.fullPivLu().solve(right);
    if (!step.allFinite()) break;
    last_step = step.template lpNorm<Eigen::Infinity>();
    out.y += step;
  }
  return std::nullopt;
}

}  // namespace gearrattle::core::internal
