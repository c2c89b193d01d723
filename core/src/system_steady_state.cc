#include "gearrattle/system_steady_state.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "period_detection.h"
#include "system_orbit_observer.h"
#include "system_propagator.h"

namespace gearrattle::core {
namespace {

// Default strobe tolerances, relative to the length scale: the exact map converges to its
// last bits (a few hundred ulps of the clearances), CVODE's per-period error sits far
// above that (as the gear pair's 1e-17 m and 1e-13 m are of b = 50 um).
constexpr double kExactRelativeTolerance = 1e-13;
constexpr double kCvodeRelativeTolerance = 1e-9;

Eigen::VectorXd Entries(const std::vector<double>& x, int n) {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < static_cast<int>(x.size()); ++i) v(i) = x[i];
  return v;
}

// The fastest natural rate with every element in contact, sqrt(max eig M^-1 K_all); the
// forcing's rate when nothing is stiff.
double FastestNaturalRate(const internal::SystemDynamics& d) {
  Eigen::MatrixXd k = d.stiffness();
  for (const internal::SystemElement& e : d.elements()) k += e.stiffness * e.direction * e.direction.transpose();
  const Eigen::LLT<Eigen::MatrixXd> m(d.mass());
  const Eigen::MatrixXd l_inverse = m.matrixL().solve(Eigen::MatrixXd::Identity(d.size(), d.size()));
  const Eigen::MatrixXd symmetric = l_inverse * k * l_inverse.transpose();
  const double largest =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(symmetric, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
  return largest > 0.0 ? std::sqrt(largest) : d.omega();
}

SteadyOutcome FromRun(RunOutcome outcome) {
  return outcome == RunOutcome::kCancelled ? SteadyOutcome::kCancelled : SteadyOutcome::kSolverFailure;
}

}  // namespace

void SystemSteadyOptions::CheckInto(ViolationCollector* v, int coordinates) const {
  // The solver and the initial state belong to the system message in the API, as they
  // belong to the model of a gear pair: the solver's own names ("model.solver.kind") are
  // moved there.
  ViolationCollector solver_violations;
  solver.CheckInto(&solver_violations);
  for (FieldViolation violation : solver_violations.violations()) {
    const std::string prefix = "model.";
    if (violation.field.rfind(prefix, 0) == 0) {
      violation.field = "system." + violation.field.substr(prefix.size());
    }
    v->Append({violation});
  }
  for (const auto& [field, x] : {std::pair{"system.initial_state.q", &initial_q},
                                 std::pair{"system.initial_state.v", &initial_v}}) {
    if (!x->empty() && static_cast<int>(x->size()) != coordinates) {
      v->Add(field, std::to_string(x->size()) + " entries",
             std::to_string(coordinates) + " entries, one per coordinate");
      continue;
    }
    for (std::size_t i = 0; i < x->size(); ++i) {
      v->RequireFinite(std::string(field) + "[" + std::to_string(i) + "]", (*x)[i]);
    }
  }
  v->RequireIntInRange("options.max_periods", max_periods, 2, 10000000);
  v->RequireIntInRange("options.max_multiplicity", max_multiplicity, 1, 64);
  if (tolerance != 0.0) v->RequireInRange("options.x_tolerance_m", tolerance, 1e-300, 1e300, true);
}

double SystemLengthScale(const SystemModel& system) {
  double scale = 0.0;
  for (const ClearanceSpec& c : system.clearances) {
    if (c.upper) scale = std::max(scale, std::abs(*c.upper));
    if (c.lower) scale = std::max(scale, std::abs(*c.lower));
    if (c.upper && c.lower) scale = std::max(scale, *c.upper - *c.lower);
  }
  return scale > 0.0 && std::isfinite(scale) ? scale : 1.0;
}

SystemSteadyResult SolveSystemSteadyState(const SystemModel& system,
                                          const SystemSteadyOptions& options,
                                          const CancellationToken* cancel) {
  ValidateSystem(system);
  ViolationCollector violations;
  options.CheckInto(&violations, system.size());
  violations.ThrowIfAny();

  const auto started = std::chrono::steady_clock::now();
  SystemSteadyResult result;
  auto finish = [&]() {
    result.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return result;
  };
  auto propagator = internal::MakeSystemPropagator(system, options.solver);
  const internal::SystemDynamics& dynamics = propagator->dynamics();
  const int n = system.size();
  const double period = system.Period();
  const double length = SystemLengthScale(system);
  const double tolerance =
      options.tolerance != 0.0
          ? options.tolerance
          : length * (options.solver.kind == SolverKind::kExact ? kExactRelativeTolerance
                                                                : kCvodeRelativeTolerance);
  const double rate = FastestNaturalRate(dynamics);

  internal::SystemPhaseState phase;
  phase.q = Entries(options.initial_q, n);
  phase.v = Entries(options.initial_v, n);
  phase.region = dynamics.RegionOf(phase.q, phase.v);
  using Vector = Eigen::VectorXd;
  internal::StrobeTest<Vector> test;
  test.within = [tolerance, rate, n](const Vector& a, const Vector& b) {
    const Vector d = (a - b).cwiseAbs();
    return d.head(n).maxCoeff() < tolerance && d.tail(n).maxCoeff() < tolerance * rate;
  };
  test.distance = [rate, n](const Vector& a, const Vector& b) {
    const Vector d = (a - b).cwiseAbs();
    return std::max(d.head(n).maxCoeff(), d.tail(n).maxCoeff() / rate);
  };
  test.min_spread = tolerance;
  Vector initial(2 * n);
  initial << phase.q, phase.v;
  const internal::StrobeIteration<Vector> iterated = internal::IterateStrobes(
      initial, options.max_periods, options.max_multiplicity, test, [&](int p, Vector* y) {
        const RunOutcome outcome = propagator->Advance(p, 0.0, period, &phase, nullptr, cancel);
        *y << phase.q, phase.v;
        return outcome;
      });
  result.statistics = propagator->statistics();
  if (iterated.outcome != RunOutcome::kCompleted) {
    result.outcome = FromRun(iterated.outcome);
    result.message = iterated.outcome == RunOutcome::kCancelled ? "cancelled by the caller"
                                                                : propagator->failure_message();
    return finish();
  }
  const int k = iterated.multiplicity > 0 ? iterated.multiplicity : 1;
  if (iterated.multiplicity > 0) {
    result.outcome = SteadyOutcome::kConverged;
    result.periods_to_converge = iterated.periods;
    result.multiplicity = iterated.multiplicity;
  } else {
    result.message = "no period-k repetition (k <= " + std::to_string(options.max_multiplicity) +
                     ") within " + std::to_string(options.max_periods) +
                     " periods: chaos, quasi-periodic motion, a drift or a long transient";
  }
  for (int j = k - 1; j >= 0; --j) {
    const Vector& y = iterated.history[iterated.history.size() - 1 - j];
    result.strobe_states.emplace_back(y.data(), y.data() + y.size());
  }

  internal::SystemOrbitObserver orbit(dynamics, k * period, length);
  orbit.Start(phase.q);
  for (int p = 0; p < k; ++p) {
    const RunOutcome outcome = propagator->Advance(p, 0.0, period, &phase, &orbit, cancel);
    if (outcome != RunOutcome::kCompleted) {
      result.outcome = FromRun(outcome);
      result.message = outcome == RunOutcome::kCancelled ? "cancelled by the caller"
                                                         : propagator->failure_message();
      result.statistics = propagator->statistics();
      return finish();
    }
  }
  orbit.Finish(&result);
  if (result.converged() && options.compute_floquet) {
    result.floquet = internal::AnalyzeSystemMonodromy(
        orbit.monodromy(), orbit.grazing_margin() < kGrazingTolerance * length);
  }
  result.statistics = propagator->statistics();
  return finish();
}

}  // namespace gearrattle::core
