#include "gear_pair_branch.h"

#include <cmath>
#include <utility>
#include <vector>

#include "gearrattle/input_error.h"
#include "gearrattle/model.h"
#include "orbit_pass.h"

namespace gearrattle::core::internal {
namespace {

// Central differences of P in lambda with h = this times max(|lambda|, L): the
// truncation error h^2 P''' / 6 and the rounding eps |P| / h are both near 1e-11.
constexpr double kRelativeParameterStep = 1e-6;
// See MergesIntoHalfPeriod.
constexpr double kMergeSeparation = 1e-3;

}  // namespace

GearPairBranch::GearPairBranch(const ContinuationSpec& spec, int multiplicity,
                               const Model& start_model, const BranchCallback& on_point)
    : spec_(spec),
      k_(multiplicity),
      b_(start_model.half_backlash_m),
      bw_(start_model.half_backlash_m * start_model.NaturalFrequency()),
      range_(std::abs(spec.stop - spec.start)),
      on_point_(on_point) {}

std::optional<Model> GearPairBranch::ModelAt(double lambda) const {
  ModelInputSpecs specs{spec_.gear_pair, spec_.loading, spec_.steady.initial_state};
  ApplySweepValue(spec_.parameter, lambda, &specs);
  try {
    return ResolveModel(specs.gear_pair, specs.loading, spec_.damping_law).model;
  } catch (const InvalidInputError&) {
    return std::nullopt;
  }
}

Vector3 GearPairBranch::Scale(const State& z, double lambda) const {
  return {z.x_m / b_, z.v_m_s / bw_, lambda / range_};
}

State GearPairBranch::StateOf(const Vector3& y) const { return {y(0) * b_, y(1) * bw_}; }

RunOutcome GearPairBranch::MapAt(double lambda, const State& z, bool with_jacobian,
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

RunOutcome GearPairBranch::Linearize(const Vector3& y, Linearization* out,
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

Vector3 GearPairBranch::Tangent(const Eigen::Matrix<double, 2, 3>& jacobian,
                                const Vector3& previous) const {
  Vector3 t = Vector3(jacobian.row(0)).cross(Vector3(jacobian.row(1)));
  const double size = t.norm();
  if (!(size > 0.0)) return previous;
  t /= size;
  return t.dot(previous) < 0.0 ? Vector3(-t) : t;
}

double GearPairBranch::PeriodDoublingTest(const ScaledMatrix2& monodromy) const {
  const double scale = std::exp(monodromy.log_scale);
  return 1.0 + monodromy.m.Trace() * scale + monodromy.m.Determinant() * scale * scale;
}

std::optional<double> GearPairBranch::NeimarkSackerTest(const ScaledMatrix2& monodromy) const {
  const double half_trace = 0.5 * monodromy.m.Trace();
  const double det = monodromy.m.Determinant();
  if (half_trace * half_trace - det >= 0.0) return std::nullopt;  // real multipliers
  return std::exp(monodromy.LogDeterminant()) - 1.0;
}

RunOutcome GearPairBranch::DescribeOrbit(const Vector3& y, SteadyStateResult* orbit,
                                         Signature* signature, const CancellationToken* cancel) {
  const double lambda = ParameterOf(y);
  const std::optional<Model> model = ModelAt(lambda);
  if (!model) return RunOutcome::kSolverFailure;
  const State z = StateOf(y);
  std::unique_ptr<Propagator> propagator = MakePropagator(*model, spec_.steady.solver);
  PhaseState phase_state{z, InitialRegion(*model, z, model->phase_rad)};
  *orbit = SteadyStateResult{};
  std::vector<State> cycle;
  const RunOutcome outcome =
      WalkOrbit(*model, propagator.get(), k_,
                {.samples_per_period = spec_.steady.samples_per_period, .keep_samples = false,
                 .with_floquet = true, .with_envelopes = spec_.steady.compute_envelopes},
                &phase_state, orbit, cancel, &cycle);
  if (outcome != RunOutcome::kCompleted) return outcome;
  cycle.back() = z;  // the branch's state: the cycle closes on it to the corrector's tolerance
  orbit->outcome = SteadyOutcome::kConverged;
  orbit->multiplicity = k_;
  orbit->poincare_points = std::move(cycle);
  orbit->statistics = propagator->statistics();
  *signature = {orbit->metrics.status, orbit->metrics.entries_driving,
                orbit->metrics.entries_driven};
  return RunOutcome::kCompleted;
}

std::optional<Vector3> GearPairBranch::DoublingDirection(const ScaledMatrix2& monodromy) const {
  // An eigenvector of M for mu = -1: a row of M + I is orthogonal to it.
  const double scale = std::exp(monodromy.log_scale);
  const Matrix2& m = monodromy.m;
  const double r11 = m.a11 * scale + 1.0, r12 = m.a12 * scale;
  const double r21 = m.a21 * scale, r22 = m.a22 * scale + 1.0;
  const State direction = std::hypot(r11, r12) >= std::hypot(r21, r22) ? State{-r12, r11}
                                                                       : State{r22, -r21};
  Vector3 scaled(direction.x_m / b_, direction.v_m_s / bw_, 0.0);
  const double size = scaled.norm();
  if (!(size > 0.0) || !std::isfinite(size)) return std::nullopt;
  return Vector3(scaled / size);
}

bool GearPairBranch::MergesIntoHalfPeriod(const SteadyStateResult& orbit) const {
  const std::vector<State>& cycle = orbit.poincare_points;
  const std::size_t k = cycle.size();
  if (k < 2 || k % 2 != 0) return false;
  const State& half = cycle[k / 2 - 1];
  const State& whole = cycle[k - 1];
  const double separation = std::max(std::abs(half.x_m - whole.x_m) / b_,
                                     std::abs(half.v_m_s - whole.v_m_s) / bw_);
  return separation < kMergeSeparation;
}

void GearPairBranch::Report(std::size_t index, const Vector3& y, SteadyStateResult orbit,
                            BranchEvent event, int iterations, const DoubledStart* doubled) const {
  BranchPoint point;
  point.index = index;
  point.value = ParameterOf(y);
  point.event = event;
  point.orbit = std::move(orbit);
  point.orbit.periods_to_converge = iterations;
  if (doubled != nullptr) {
    point.doubled_branch_start = doubled->state;
    point.doubled_branch_value = doubled->value;
  }
  if (on_point_) on_point_(point);
}

}  // namespace gearrattle::core::internal
