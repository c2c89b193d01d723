#include "strobe_accelerator.h"

#include <cmath>

namespace gearrattle::core::internal {

bool StrobeAccelerator::WantsJump() const {
  // Before the first attempt two periods measure the contraction; after one, a single
  // period measures the new point's residual.
  const bool measured = attempts_ > 0 || std::isfinite(previous_);
  return enabled_ && measured && attempts_ < kMaxAttempts && periods_since_attempt_ >= 1 &&
         last_ < kMaxContraction * previous_ && last_ < kStartFraction * length_ &&
         last_ > kMinResidualFactor * tolerance_;
}

void StrobeAccelerator::Observe(const Vector& before, const Vector& after) {
  previous_ = last_;
  last_ = test_.distance(before, after);
  ++periods_since_attempt_;
}

std::optional<StrobeAccelerator::Vector> StrobeAccelerator::Jump(const Vector& before,
                                                                 const Vector& after,
                                                                 const ScaledMatrix& tangent) {
  const double moved = test_.distance(before, after);
  ++attempts_;
  periods_since_attempt_ = 0;
  // A plain period after any attempt before the next: it measures the new point's residual.
  previous_ = std::numeric_limits<double>::infinity();
  last_ = moved;
  const Eigen::MatrixXd phi = tangent.m * std::exp(tangent.log_scale);
  if (!phi.allFinite()) return std::nullopt;
  const Eigen::VectorXcd multipliers =
      Eigen::EigenSolver<Eigen::MatrixXd>(phi, /*computeEigenvectors=*/false).eigenvalues();
  if (!(multipliers.cwiseAbs().maxCoeff() < kMaxMultiplier)) return std::nullopt;
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(phi.rows(), phi.cols());
  const Vector step = (identity - phi).partialPivLu().solve(after - before);
  const Vector jumped = before + step;
  // A step within the convergence test of `before` would let that test pass on a point
  // that is not P(before): the plain period decides instead.
  if (test_.within(jumped, before)) return std::nullopt;
  const double reach = test_.distance(jumped, after);
  if (!jumped.allFinite() || !(reach <= kMaxStepFactor * moved) ||
      !(reach <= kMaxStepLengths * length_)) {
    return std::nullopt;
  }
  ++jumps_;
  return jumped;
}

}  // namespace gearrattle::core::internal
