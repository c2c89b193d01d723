#include "system_branch.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <utility>

#include "system_period_map.h"

namespace gearrattle::core::internal {
namespace {

// Central differences of P in lambda with h = this times max(|lambda|, range): O(h^2)
// truncation, rounding ~1e-16 / h of the map's size, both far below the corrector's
// tolerance.
constexpr double kRelativeParameterStep = 1e-6;
// See MergesIntoHalfPeriod and Confirms.
constexpr double kMergeSeparation = 1e-3;
constexpr double kUnitCircleTolerance = 1e-3;

}  // namespace

std::optional<std::string> SystemInvalidAt(const SystemContinuationSpec& spec, double value) {
  try {
    ValidateSystem(SystemAt(spec.system, spec.parameter, value));
  } catch (const InvalidInputError& error) {
    return error.violations().front().Describe();
  }
  return std::nullopt;
}

SystemBranch::SystemBranch(const SystemContinuationSpec& spec, int k, double length, double rate,
                           const SystemBranchCallback& on_point)
    : spec_(spec), k_(k), n_(spec.system.size()), d_(2 * spec.system.size()),
      range_(std::abs(spec.stop - spec.start)), length_(length),
      structural_(spec.parameter.kind != SystemParameter::Kind::kFrequencyHz &&
                  spec.parameter.kind != SystemParameter::Kind::kExcitationScale),
      on_point_(on_point) {
  scale_ = Vector::Constant(d_, 1.0 / length);
  scale_.tail(n_) /= rate;
}

SystemBranch::Vector SystemBranch::Scale(const Vector& z, double lambda) const {
  Vector y(d_ + 1);
  y << z.cwiseProduct(scale_), lambda / range_;
  return y;
}

CorrectorSettings SystemBranch::corrector() const {
  return {12, 1e-10, std::numeric_limits<double>::infinity()};
}

RunOutcome SystemBranch::Map(double lambda, const Vector& z, Vector* image, Matrix* monodromy,
                             const CancellationToken* cancel) {
  // A structural parameter may leave the valid systems a little past the interval's end
  // (a predictor step, a difference quotient): the branch ends there, nothing is run.
  if (structural_) {
    if (const std::optional<std::string> why = SystemInvalidAt(spec_, lambda)) {
      failure_ = "the system is not valid at " + ToString(spec_.parameter) + " = " +
                 FormatDouble(lambda) + ": " + *why;
      return RunOutcome::kSolverFailure;
    }
  }
  SystemPeriodMap map(SystemAt(spec_.system, spec_.parameter, lambda), spec_.steady.solver);
  SystemPeriodMap::Image out;
  const RunOutcome outcome = map.Apply(z, k_, monodromy != nullptr, &out, cancel);
  if (outcome != RunOutcome::kCompleted) {
    failure_ = map.failure();
    return outcome;
  }
  *image = std::move(out.state);
  if (monodromy != nullptr) *monodromy = std::move(out.jacobian);
  return RunOutcome::kCompleted;
}

RunOutcome SystemBranch::Linearize(const Vector& y, Linearization* out,
                                   const CancellationToken* cancel) {
  const Vector z = StateOf(y);
  const double lambda = ParameterOf(y);
  Vector image;
  RunOutcome outcome = Map(lambda, z, &image, &out->monodromy, cancel);
  if (outcome != RunOutcome::kCompleted) return outcome;
  out->residual = (image - z).cwiseProduct(scale_);
  const double h = kRelativeParameterStep * std::max(std::abs(lambda), range_);
  Vector up, down;
  outcome = Map(lambda + h, z, &up, nullptr, cancel);
  if (outcome != RunOutcome::kCompleted) return outcome;
  outcome = Map(lambda - h, z, &down, nullptr, cancel);
  if (outcome != RunOutcome::kCompleted) return outcome;
  out->jacobian.resize(d_, d_ + 1);
  const Matrix identity = Matrix::Identity(d_, d_);
  out->jacobian.leftCols(d_) =
      scale_.asDiagonal() * (out->monodromy - identity) * scale_.cwiseInverse().asDiagonal();
  out->jacobian.col(d_) = ((up - down) / (2.0 * h)).cwiseProduct(scale_) * range_;
  return RunOutcome::kCompleted;
}

SystemBranch::Vector SystemBranch::Tangent(const Matrix& jacobian, const Vector& previous) const {
  Matrix a(d_ + 1, d_ + 1);
  a.topRows(d_) = jacobian;
  a.row(d_) = previous.transpose();
  Vector b = Vector::Zero(d_ + 1);
  b(d_) = 1.0;
  Vector t = a.fullPivLu().solve(b);
  const double size = t.norm();
  if (!(size > 0.0) || !std::isfinite(size)) return previous;
  t /= size;
  if (t.dot(previous) < 0.0) t = -t;
  return t;
}

RunOutcome SystemBranch::DescribeOrbit(const Vector& y, SystemSteadyResult* orbit,
                                       Signature* signature, const CancellationToken* cancel) {
  SystemPeriodMap map(SystemAt(spec_.system, spec_.parameter, ParameterOf(y)), spec_.steady.solver);
  const RunOutcome outcome = DescribeSystemPeriodicOrbit(&map, StateOf(y), k_, length_, cancel, orbit);
  if (outcome != RunOutcome::kCompleted) return outcome;
  signature->clear();
  for (const ClearanceMetrics& c : orbit->clearances) {
    signature->push_back(c.entries_upper);
    signature->push_back(c.entries_lower);
  }
  return RunOutcome::kCompleted;
}

double SystemBranch::PeriodDoublingTest(const Matrix& monodromy) const {
  return (monodromy + Matrix::Identity(d_, d_)).partialPivLu().determinant();
}

std::optional<double> SystemBranch::NeimarkSackerTest(const Matrix& monodromy) const {
  const Eigen::VectorXcd mu = Eigen::EigenSolver<Matrix>(monodromy, false).eigenvalues();
  bool complex_pair = false;
  for (Eigen::Index i = 0; i < mu.size(); ++i) {
    if (std::abs(mu(i).imag()) > 1e-12 * std::abs(mu(i))) complex_pair = true;
  }
  if (!complex_pair) return std::nullopt;
  // The product carried as a mantissa and a power of two: with 2N multipliers it has
  // N (2N - 1) factors, which could leave the doubles for large N.
  std::complex<double> product = 1.0;
  int exponent = 0;
  for (Eigen::Index i = 0; i < mu.size(); ++i) {
    for (Eigen::Index j = i + 1; j < mu.size(); ++j) {
      // Each factor scaled to [0.5, 1) before it multiplies: |mu| up to the doubles' range.
      std::complex<double> factor = mu(i) * mu(j) - 1.0;
      int e = 0;
      std::frexp(std::abs(factor), &e);
      factor *= std::ldexp(1.0, -e);
      exponent += e;
      product *= factor;
    }
  }
  return std::ldexp(product.real(), std::clamp(exponent, -1000, 1000));
}

bool SystemBranch::Confirms(BranchEvent event, const Matrix& monodromy) const {
  if (event != BranchEvent::kNeimarkSacker) return true;
  const Eigen::VectorXcd mu = Eigen::EigenSolver<Matrix>(monodromy, false).eigenvalues();
  for (Eigen::Index i = 0; i < mu.size(); ++i) {
    if (std::abs(mu(i).imag()) > 1e-12 * std::abs(mu(i)) &&
        std::abs(std::abs(mu(i)) - 1.0) < kUnitCircleTolerance) {
      return true;
    }
  }
  return false;
}

std::optional<SystemBranch::Vector> SystemBranch::DoublingDirection(const Matrix& monodromy) const {
  const Matrix scaled = scale_.asDiagonal() * (monodromy + Matrix::Identity(d_, d_)) *
                        scale_.cwiseInverse().asDiagonal();
  const Eigen::JacobiSVD<Matrix> svd(scaled, Eigen::ComputeFullV);
  Vector direction = Vector::Zero(d_ + 1);
  direction.head(d_) = svd.matrixV().col(d_ - 1);
  if (!direction.allFinite()) return std::nullopt;
  return direction;
}

SystemBranch::DoubledStart SystemBranch::DoubledStartAt(const Vector& y) const {
  const Vector z = StateOf(y);
  return {std::vector<double>(z.data(), z.data() + z.size()), ParameterOf(y)};
}

bool SystemBranch::MergesIntoHalfPeriod(const SystemSteadyResult& orbit) const {
  const std::vector<std::vector<double>>& cycle = orbit.strobe_states;
  const std::size_t k = cycle.size();
  if (k < 2 || k % 2 != 0) return false;
  const Eigen::Map<const Vector> half(cycle[k / 2 - 1].data(), d_);
  const Eigen::Map<const Vector> whole(cycle[k - 1].data(), d_);
  return (half - whole).cwiseProduct(scale_).lpNorm<Eigen::Infinity>() < kMergeSeparation;
}

void SystemBranch::Report(std::size_t index, const Vector& y, SystemSteadyResult orbit,
                          BranchEvent event, int iterations, const DoubledStart* doubled) const {
  SystemBranchPoint point;
  point.index = index;
  point.value = ParameterOf(y);
  point.orbit = std::move(orbit);
  point.orbit.periods_to_converge = iterations;
  point.event = event;
  if (doubled != nullptr) {
    point.doubled_branch_start = doubled->state;
    point.doubled_branch_value = doubled->value;
  }
  on_point_(point);
}

}  // namespace gearrattle::core::internal
