// Internal: a system's continuation problem for BranchTracer (branch_tracer.h), in the
// scaled space y = (q / L, q' / (L r), lambda / |stop - start|), L the system's length
// scale and r its fastest natural rate: the residual P^k(z; lambda) - z, its Jacobian
// [D (M - I) D^-1 | D dP/dlambda range] with the exact monodromy M and the parameter
// derivative by central differences, the tangent by one LU solve, the test functions from
// the 2N multipliers, and the orbit at a point described by the system's observer.
#pragma once

#include <Eigen/Dense>

#include <optional>
#include <string>
#include <vector>

#include "branch_corrector.h"
#include "gearrattle/system_continuation.h"

namespace gearrattle::core::internal {

// Why the system at a value of the spec's parameter is not valid, or nothing.
std::optional<std::string> SystemInvalidAt(const SystemContinuationSpec& spec, double value);

class SystemBranch {
 public:
  using Vector = Eigen::VectorXd;
  using Matrix = Eigen::MatrixXd;
  struct Linearization {
    using Monodromy = Matrix;
    Vector residual;   // F(y), D entries
    Matrix jacobian;   // D x (D + 1)
    Matrix monodromy;  // unscaled, D x D
  };
  using Orbit = SystemSteadyResult;
  using Signature = std::vector<int>;  // per element: its entries at the upper, lower stop
  struct DoubledStart {
    std::vector<double> state;  // 2N: q then q', the strobe state of a period-2k orbit
    double value = 0.0;         // the parameter value it was found at
  };

  // `length` and `rate` the scales of q and of q' / q; `on_point` receives Report's points.
  SystemBranch(const SystemContinuationSpec& spec, int k, double length, double rate,
               const SystemBranchCallback& on_point);

  int dimension() const { return d_; }
  Vector Scale(const Vector& z, double lambda) const;
  Vector StateOf(const Vector& y) const { return y.head(d_).cwiseQuotient(scale_); }
  double ParameterOf(const Vector& y) const { return y(d_) * range_; }

  RunOutcome Linearize(const Vector& y, Linearization* out, const CancellationToken* cancel);
  // Converged when the scaled residual is below 1e-10 (the exact map is accurate to
  // ~1e-13 of the length scale: a thousand times that) after at least one step, within 12.
  CorrectorSettings corrector() const;
  Vector Tangent(const Matrix& jacobian, const Vector& previous) const;

  // The orbit at y, k periods: metrics, multipliers, its k strobe states.
  RunOutcome DescribeOrbit(const Vector& y, SystemSteadyResult* orbit, Signature* signature,
                           const CancellationToken* cancel);

  double FoldTest(const Vector& tangent) const { return tangent(d_); }
  // det(M + I).
  double PeriodDoublingTest(const Matrix& monodromy) const;
  // prod_{i<j} (mu_i mu_j - 1), the bialternate product's determinant: continuous where
  // a complex pair turns into two real multipliers, zero where a pair crosses the unit
  // circle; nullopt when every multiplier is real.
  std::optional<double> NeimarkSackerTest(const Matrix& monodromy) const;
  // A Neimark-Sacker point has a complex pair within 1e-3 of the unit circle (located to
  // ~1e-6 of a step, the modulus is within ~1e-5 of 1; a neutral saddle's pairs are far
  // from it); the other events always are.
  bool Confirms(BranchEvent event, const Matrix& monodromy) const;
  // The unit null vector of M + I in the scaled space (the last right singular vector).
  std::optional<Vector> DoublingDirection(const Matrix& monodromy) const;
  DoubledStart DoubledStartAt(const Vector& y) const;
  // Whether a period-k orbit (k even) is a period-k/2 one: its strobe states k/2 periods
  // apart within 1e-3 in the scaled space, as for the gear pair.
  bool MergesIntoHalfPeriod(const SystemSteadyResult& orbit) const;

  int multiplicity() const { return k_; }
  void SetMultiplicity(int k) { k_ = k; }
  const std::string& failure() const { return failure_; }

  void Report(std::size_t index, const Vector& y, SystemSteadyResult orbit, BranchEvent event,
              int iterations, const DoubledStart* doubled) const;

 private:
  // P^k(z) at lambda and, when asked, its monodromy.
  RunOutcome Map(double lambda, const Vector& z, Vector* image, Matrix* monodromy,
                 const CancellationToken* cancel);

  const SystemContinuationSpec& spec_;
  int k_;
  const int n_, d_;
  const double range_;
  const double length_;
  const bool structural_;  // the parameter changes the system's structure: check each value
  Vector scale_;
  const SystemBranchCallback& on_point_;
  std::string failure_;
};

}  // namespace gearrattle::core::internal
