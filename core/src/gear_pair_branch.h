// Internal: the gear pair's continuation problem for BranchTracer (branch_tracer.h), in
// the scaled space y = (x / b, v / (b w_n), lambda / L), L = |stop - start|, with b and
// w_n those of the model at the start: the residual F(y) = P^k(z; lambda) - z (scaled the
// same way), its Jacobian J = [D (M - I) D^-1 | D dP/dlambda L] (2 x 3), the tangent (the
// null vector of J, a cross product), the test functions from the 2 x 2 monodromy, and
// the orbit at a point described by the gear pair's walk.
#pragma once

#include <Eigen/Dense>

#include <optional>
#include <string>

#include "branch_corrector.h"
#include "gearrattle/continuation.h"
#include "stroboscopic_map.h"

namespace gearrattle::core::internal {

using Vector3 = Eigen::Vector3d;

// What the arc sequence of an orbit looks like, coarsely: a change means a contact was
// gained or lost between two branch points.
struct Signature {
  ImpactStatus status = ImpactStatus::kNoContact;
  int entries_driving = -1;
  int entries_driven = -1;
  bool operator==(const Signature&) const = default;
};

class GearPairBranch {
 public:
  using Vector = Vector3;
  struct Linearization {
    using Monodromy = ScaledMatrix2;
    Eigen::Vector2d residual;
    Eigen::Matrix<double, 2, 3> jacobian;
    ScaledMatrix2 monodromy;  // unscaled M at the point
  };
  using Orbit = SteadyStateResult;
  using Signature = internal::Signature;
  struct DoubledStart {
    State state;
    double value = 0.0;
  };

  GearPairBranch(const ContinuationSpec& spec, int multiplicity, const Model& start_model,
                 const BranchCallback& on_point);

  // The model at a parameter value; nullopt where it does not resolve (out of range).
  std::optional<Model> ModelAt(double lambda) const;

  Vector3 Scale(const State& z, double lambda) const;
  State StateOf(const Vector3& y) const;
  double ParameterOf(const Vector3& y) const { return y(2) * range_; }

  // F and J at y. Anything but kCompleted: failure() says why (an unresolvable model is
  // kSolverFailure with that message).
  RunOutcome Linearize(const Vector3& y, Linearization* out, const CancellationToken* cancel);
  // Converged when the scaled residual is below 1e-11 of b (5e-16 m at the defaults: a
  // few hundred ulps of the map's rounding) and the last scaled step below 1e-10, within
  // 8 Newton steps (a good predictor converges in 2-4; more means the step was too long
  // or crossed a kink).
  CorrectorSettings corrector() const { return {8, 1e-11, 1e-10}; }

  // The unit null vector of J, oriented along `previous`.
  Vector3 Tangent(const Eigen::Matrix<double, 2, 3>& jacobian, const Vector3& previous) const;

  // The orbit at y (k periods from its strobe point): metrics, Floquet analysis, the k
  // strobe points; and its signature.
  RunOutcome DescribeOrbit(const Vector3& y, SteadyStateResult* orbit, Signature* signature,
                           const CancellationToken* cancel);

  double FoldTest(const Vector3& tangent) const { return tangent(2); }
  double PeriodDoublingTest(const ScaledMatrix2& monodromy) const;
  // det M - 1, or nullopt when the multipliers are real.
  std::optional<double> NeimarkSackerTest(const ScaledMatrix2& monodromy) const;
  // Every located zero is its event: det M - 1 is tested only while the multipliers are a
  // complex pair, whose modulus it is.
  bool Confirms(BranchEvent, const ScaledMatrix2&) const { return true; }
  // The unit null vector of M + I in the scaled space, from a row of M + I (orthogonal
  // to it); nothing when M + I vanishes.
  std::optional<Vector3> DoublingDirection(const ScaledMatrix2& monodromy) const;
  DoubledStart DoubledStartAt(const Vector3& y) const { return {StateOf(y), ParameterOf(y)}; }
  // Whether a period-k orbit (k even) is a period-k/2 one: its strobe points k/2 periods
  // apart within 1e-3 (scaled by b and b w_n). Away from the bifurcation the points of a
  // 2-cycle lie far apart (1e-2 and more at the defaults), at the located point they
  // differ by ~1e-5.
  bool MergesIntoHalfPeriod(const SteadyStateResult& orbit) const;

  int multiplicity() const { return k_; }
  void SetMultiplicity(int k) { k_ = k; }
  const std::string& failure() const { return failure_; }

  // The point to the caller as a BranchPoint.
  void Report(std::size_t index, const Vector3& y, SteadyStateResult orbit, BranchEvent event,
              int iterations, const DoubledStart* doubled) const;

 private:
  RunOutcome MapAt(double lambda, const State& z, bool with_jacobian,
                   StroboscopicMap::Image* image, const CancellationToken* cancel);

  ContinuationSpec spec_;
  int k_;
  double b_;
  double bw_;     // b w_n
  double range_;  // L
  const BranchCallback& on_point_;
  std::string failure_;
};

}  // namespace gearrattle::core::internal
