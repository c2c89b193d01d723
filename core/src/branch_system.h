// Internal: the continuation problem in the scaled space y = (x / b, v / (b w_n),
// lambda / L), L = |stop - start|, with b and w_n those of the model at the start: the
// residual F(y) = P^k(z; lambda) - z (scaled the same way), its Jacobian
// J = [D (M - I) D^-1 | D dP/dlambda L] (2 x 3), the branch's tangent (the null vector of
// J), and the pseudo-arclength corrector.
#pragma once

#include <Eigen/Dense>

#include <optional>
#include <string>

#include "gearrattle/continuation.h"
#include "stroboscopic_map.h"

namespace gearrattle::core::internal {

using Vector3 = Eigen::Vector3d;

struct Linearization {
  Eigen::Vector2d residual;
  Eigen::Matrix<double, 2, 3> jacobian;
  ScaledMatrix2 monodromy;  // unscaled M at the point
};

class BranchSystem {
 public:
  BranchSystem(const ContinuationSpec& spec, int multiplicity, const Model& start_model);

  // The model at a parameter value; nullopt where it does not resolve (out of range).
  std::optional<Model> ModelAt(double lambda) const;

  Vector3 Scale(const State& z, double lambda) const;
  State StateOf(const Vector3& y) const;
  double ParameterOf(const Vector3& y) const { return y(2) * range_; }

  // F and J at y. Anything but kCompleted: failure() says why (an unresolvable model is
  // kSolverFailure with that message).
  RunOutcome Linearize(const Vector3& y, Linearization* out, const CancellationToken* cancel);

  // Newton on [F(y) = 0, t . (y - prediction) = 0] from the prediction. The converged
  // point and its linearization, or nullopt (failure() says why when a map failed).
  struct Corrected {
    Vector3 y;
    Linearization linearization;
    int iterations = 0;
  };
  std::optional<Corrected> Correct(const Vector3& prediction, const Vector3& tangent,
                                   const CancellationToken* cancel, RunOutcome* outcome);

  // The unit null vector of J, oriented along `previous`.
  static Vector3 Tangent(const Eigen::Matrix<double, 2, 3>& jacobian, const Vector3& previous);

  int multiplicity() const { return k_; }
  double length_scale() const { return b_; }     // b
  double velocity_scale() const { return bw_; }  // b w_n
  const std::string& failure() const { return failure_; }

 private:
  RunOutcome MapAt(double lambda, const State& z, bool with_jacobian,
                   StroboscopicMap::Image* image, const CancellationToken* cancel);

  ContinuationSpec spec_;
  int k_;
  double b_;
  double bw_;     // b w_n
  double range_;  // L
  std::string failure_;
};

}  // namespace gearrattle::core::internal
