#include "branch_system.h"

#include <cmath>
#include <utility>

#include "gearrattle/input_error.h"
#include "gearrattle/model.h"

namespace gearrattle::core::internal {
namespace {

// Newton iterations of the corrector before the step is declared failed: a good
// predictor converges in 2-4; more means the step was too long or crossed a kink.
constexpr int kMaxCorrectorIterations = 8;
// Converged when the scaled residual and the last scaled step are below these: 1e-11 of
// b (5e-16 m at the defaults) is a few hundred ulps of the map's rounding, and at most a
// few ulps of the parameter range.
constexpr double kResidualTolerance = 1e-11;
constexpr double kStepTolerance = 1e-10;
// Central differences of P in lambda with h = this times max(|lambda|, L): the
// truncation error h^2 P''' / 6 and the rounding eps |P| / h are both near 1e-11.
constexpr double kRelativeParameterStep = 1e-6;

}  // namespace

BranchSystem::BranchSystem(const ContinuationSpec& spec, int multiplicity,
                           const Model& start_model)
    : spec_(spec),
      k_(multiplicity),
      b_(start_model.half_backlash_m),
      bw_(start_model.half_backlash_m * start_model.NaturalFrequency()),
      range_(std::abs(spec.stop - spec.start)) {}

std::optional<Model> BranchSystem::ModelAt(double lambda) const {
  ModelInputSpecs specs{spec_.gear_pair, spec_.loading, spec_.steady.initial_state};
  ApplySweepValue(spec_.parameter, lambda, &specs);
  try {
    return ResolveModel(specs.gear_pair, specs.loading, spec_.damping_law).model;
  } catch (const InvalidInputError&) {
    return std::nullopt;
  }
}

Vector3 BranchSystem::Scale(const State& z, double lambda) const {
  return {z.x_m / b_, z.v_m_s / bw_, lambda / range_};
}

State BranchSystem::StateOf(const Vector3& y) const { return {y(0) * b_, y(1) * bw_}; }

RunOutcome BranchSystem::MapAt(double lambda, const State& z, bool with_jacobian,
                               StroboscopicMap::Image* image, const CancellationToken* cancel) {
  const std::optional<Model> model = ModelAt(lambda);
  if (!model) {
    failure_ = "the model does not resolve at " + std::string(ToString(spec_.parameter)) +
               " = " + FormatDouble(lambda);
    return RunOutcome::kSolverFailure;
  }
  StroboscopicMap map(*model, spec_.steady.solver);
  const RunOutcome outcome = map.Apply(z, k_, with_jacobian, image, cancel);
  if (outcome != RunOutcome::kCompleted) failure_ = map.failure();
  return outcome;
}

RunOutcome BranchSystem::Linearize(const Vector3& y, Linearization* out,
                                   const CancellationToken* cancel) {
  const double lambda = ParameterOf(y);
  const State z = StateOf(y);
  StroboscopicMap::Image image;
  RunOutcome outcome = MapAt(lambda, z, /*with_jacobian=*/true, &image, cancel);
  if (outcome != RunOutcome::kCompleted) return outcome;
  out->residual = {(image.state.x_m - z.x_m) / b_, (image.state.v_m_s - z.v_m_s) / bw_};
  out->monodromy = image.jacobian;
  const double scale = std::exp(image.jacobian.log_scale);
  const Matrix2& m = image.jacobian.m;
  // D (M - I) D^-1 with D = diag(1 / b, 1 / (b w_n)).
  out->jacobian(0, 0) = m.a11 * scale - 1.0;
  out->jacobian(0, 1) = m.a12 * scale * bw_ / b_;
  out->jacobian(1, 0) = m.a21 * scale * b_ / bw_;
  out->jacobian(1, 1) = m.a22 * scale - 1.0;
  const double h = kRelativeParameterStep * std::max(std::abs(lambda), range_);
  StroboscopicMap::Image above, below;
  outcome = MapAt(lambda + h, z, /*with_jacobian=*/false, &above, cancel);
  if (outcome != RunOutcome::kCompleted) return outcome;
  outcome = MapAt(lambda - h, z, /*with_jacobian=*/false, &below, cancel);
  if (outcome != RunOutcome::kCompleted) return outcome;
  // d/d(lambda / L) = L d/dlambda.
  out->jacobian(0, 2) = (above.state.x_m - below.state.x_m) / (2.0 * h) / b_ * range_;
  out->jacobian(1, 2) = (above.state.v_m_s - below.state.v_m_s) / (2.0 * h) / bw_ * range_;
  return RunOutcome::kCompleted;
}

Vector3 BranchSystem::Tangent(const Eigen::Matrix<double, 2, 3>& jacobian, const Vector3& previous) {
  Vector3 t = Vector3(jacobian.row(0)).cross(Vector3(jacobian.row(1)));
  const double size = t.norm();
  if (!(size > 0.0)) return previous;
  t /= size;
  return t.dot(previous) < 0.0 ? Vector3(-t) : t;
}

std::optional<BranchSystem::Corrected> BranchSystem::Correct(const Vector3& prediction,
                                                              const Vector3& tangent,
                                                              const CancellationToken* cancel,
                                                              RunOutcome* outcome) {
  Corrected out;
  out.y = prediction;
  double last_step = std::numeric_limits<double>::infinity();
  for (out.iterations = 0; out.iterations <= kMaxCorrectorIterations; ++out.iterations) {
    *outcome = Linearize(out.y, &out.linearization, cancel);
    if (*outcome != RunOutcome::kCompleted) return std::nullopt;
    const Eigen::Vector2d& residual = out.linearization.residual;
    if (residual.lpNorm<Eigen::Infinity>() < kResidualTolerance && last_step < kStepTolerance) {
      return out;
    }
    if (out.iterations == kMaxCorrectorIterations) break;
    Eigen::Matrix3d system;
    system.topRows<2>() = out.linearization.jacobian;
    system.row(2) = tangent.transpose();
    Vector3 right;
    right << -residual, -tangent.dot(out.y - prediction);
    const Vector3 step = system.fullPivLu().solve(right);
    if (!step.allFinite()) break;
    last_step = step.lpNorm<Eigen::Infinity>();
    out.y += step;
  }
  return std::nullopt;
}

}  // namespace gearrattle::core::internal
