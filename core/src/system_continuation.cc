#include "gearrattle/system_continuation.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <limits>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include "system_orbit_observer.h"
#include "system_doubling.h"
#include "system_propagator.h"
#include "system_strobe.h"

namespace gearrattle::core {

void SystemContinuationSpec::CheckInto(ViolationCollector* v) const {
  if (parameter.IsInitialState()) {
    v->Add("continuation.system_parameter", ToString(parameter),
           "a parameter of the system (an initial state is a sweep's: a branch is the same "
           "orbit from every start)");
  }
  // The system at either end is checked whole by ContinueSystem; here only the numbers.
  const bool frequency = parameter.kind == SystemParameter::Kind::kFrequencyHz;
  for (const auto& [field, value] : {std::pair{"continuation.start", start},
                                     std::pair{"continuation.stop", stop}}) {
    if (frequency) {
      v->RequirePositive(field, value);
    } else {
      v->RequireFinite(field, value);
    }
  }
  if (std::isfinite(start) && std::isfinite(stop) && !(stop != start)) {
    v->Add("continuation.stop", FormatDouble(stop), "different from start");
  }
  v->RequireIntInRange("continuation.max_points", max_points, 1, 1000000);
  v->RequireInRange("continuation.initial_step", initial_step, 1e-9, 1.0, true);
  v->RequireInRange("continuation.max_step", max_step, 1e-9, 1.0, true);
  v->RequireInRange("continuation.min_step", min_step, 1e-15, 1e-2, true);
  steady.CheckInto(v, system.size());
}

namespace {

// Why the system at a value of the spec's parameter is not valid, or nothing.
std::optional<std::string> SystemInvalidAt(const SystemContinuationSpec& spec, double value) {
  try {
    ValidateSystem(SystemAt(spec.system, spec.parameter, value));
  } catch (const InvalidInputError& error) {
    return error.violations().front().Describe();
  }
  return std::nullopt;
}

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

// Newton's corrector stops when the scaled residual is below this (the exact map is
// accurate to ~1e-13 of the length scale: a thousand times that), within this many steps.
constexpr double kCorrectorTolerance = 1e-10;
constexpr int kCorrectorIterations = 12;
// Bisections that locate an event along a step (2^-30 of the step).
constexpr int kLocateIterations = 30;

struct Linearization {
  Vector residual;   // F(y), D entries
  Matrix jacobian;   // D x (D + 1)
  Matrix monodromy;  // unscaled, D x D
};

struct Corrected {
  Vector y;
  Linearization linearization;
  int iterations = 0;
};

// The continuation problem in scaled coordinates y = (q / L, q' / (L r), lambda / range).
class SystemBranch {
 public:
  SystemBranch(const SystemContinuationSpec& spec, int k, double length, double rate)
      : spec_(spec), k_(k), n_(spec.system.size()), d_(2 * spec.system.size()),
        range_(std::abs(spec.stop - spec.start)),
        structural_(spec.parameter.kind != SystemParameter::Kind::kFrequencyHz &&
                    spec.parameter.kind != SystemParameter::Kind::kExcitationScale) {
    scale_ = Vector::Constant(d_, 1.0 / length);
    scale_.tail(n_) /= rate;
  }

  int dimension() const { return d_; }
  Vector Scale(const Vector& z, double lambda) const {
    Vector y(d_ + 1);
    y << z.cwiseProduct(scale_), lambda / range_;
    return y;
  }
  Vector StateOf(const Vector& y) const { return y.head(d_).cwiseQuotient(scale_); }
  double ParameterOf(const Vector& y) const { return y(d_) * range_; }
  bool Inside(double lambda) const {
    return lambda >= std::min(spec_.start, spec_.stop) && lambda <= std::max(spec_.start, spec_.stop);
  }
  const std::string& failure() const { return failure_; }

  // P^k(z) at lambda and, when asked, its monodromy.
  RunOutcome Map(double lambda, const Vector& z, Vector* image, Matrix* monodromy,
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
    auto propagator = internal::MakeSystemPropagator(SystemAt(spec_.system, spec_.parameter, lambda),
                                                     spec_.steady.solver);
    const internal::SystemDynamics& dynamics = propagator->dynamics();
    internal::SystemPhaseState phase;
    phase.q = z.head(n_);
    phase.v = z.tail(n_);
    phase.region = dynamics.RegionOf(phase.q, phase.v);
    internal::SystemTangentObserver tangent(d_);
    for (int p = 0; p < k_; ++p) {
      const RunOutcome outcome = propagator->Advance(p, 0.0, dynamics.period(), &phase,
                                                     monodromy != nullptr ? &tangent : nullptr,
                                                     cancel);
      if (outcome != RunOutcome::kCompleted) {
        failure_ = propagator->failure_message();
        return outcome;
      }
    }
    image->resize(d_);
    *image << phase.q, phase.v;
    if (monodromy != nullptr) *monodromy = tangent.map().m * std::exp(tangent.map().log_scale);
    return RunOutcome::kCompleted;
  }

  RunOutcome Linearize(const Vector& y, Linearization* out, const CancellationToken* cancel) {
    const Vector z = StateOf(y);
    const double lambda = ParameterOf(y);
    Vector image;
    RunOutcome outcome = Map(lambda, z, &image, &out->monodromy, cancel);
    if (outcome != RunOutcome::kCompleted) return outcome;
    out->residual = (image - z).cwiseProduct(scale_);
    // dP/dlambda by central differences: O(h^2) truncation, rounding ~1e-16 / h of the
    // map's size, both far below the corrector's tolerance at h = 1e-6 of the scale.
    const double h = 1e-6 * std::max(std::abs(lambda), range_);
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

  // Newton on [F(y) = 0, t . (y - prediction) = 0].
  std::optional<Corrected> Correct(const Vector& prediction, const Vector& tangent,
                                   const CancellationToken* cancel, RunOutcome* outcome,
                                   double max_distance, int iterations = kCorrectorIterations,
                                   double tolerance = kCorrectorTolerance) {
    Corrected c;
    c.y = prediction;
    for (c.iterations = 0; c.iterations < iterations; ++c.iterations) {
      *outcome = Linearize(c.y, &c.linearization, cancel);
      if (*outcome != RunOutcome::kCompleted) return std::nullopt;
      const Vector& f = c.linearization.residual;
      if (!f.allFinite()) return std::nullopt;
      if (f.lpNorm<Eigen::Infinity>() < tolerance && c.iterations > 0) return c;
      Matrix a(d_ + 1, d_ + 1);
      a.topRows(d_) = c.linearization.jacobian;
      a.row(d_) = tangent.transpose();
      Vector b(d_ + 1);
      b << -f, -tangent.dot(c.y - prediction);
      const Vector delta = a.fullPivLu().solve(b);
      if (!delta.allFinite()) return std::nullopt;
      c.y += delta;
      // Farther from the prediction than the step itself: Newton has left for another
      // branch (it does across a grazing, where the map is not smooth); the caller retries
      // with a shorter step.
      if ((c.y - prediction).norm() > max_distance) return std::nullopt;
    }
    return std::nullopt;
  }

  // The unit null vector of J, oriented along `previous`.
  Vector Tangent(const Matrix& jacobian, const Vector& previous) const {
    Matrix a(d_ + 1, d_ + 1);
    a.topRows(d_) = jacobian;
    a.row(d_) = previous.transpose();
    Vector b = Vector::Zero(d_ + 1);
    b(d_) = 1.0;
    Vector t = a.fullPivLu().solve(b);
    t.normalize();
    if (t.dot(previous) < 0.0) t = -t;
    return t;
  }

 private:
  const SystemContinuationSpec& spec_;
  const int k_, n_, d_;
  const double range_;
  const bool structural_;  // the parameter changes the system's structure: check each value
  Vector scale_;
  std::string failure_;
};

// What the branch's test functions see at a point.
struct Tests {
  double fold = 0.0;            // the tangent's parameter component
  double doubling = 0.0;        // Re prod (1 + mu_i)
  int unstable_complex = 0;     // complex multipliers outside the unit circle
  std::vector<int> entries;     // per element: upper, lower
};

Tests TestsAt(const Vector& tangent, const Matrix& monodromy, const SystemSteadyResult& orbit) {
  Tests t;
  t.fold = tangent(tangent.size() - 1);
  const Eigen::VectorXcd mu = Eigen::EigenSolver<Matrix>(monodromy, false).eigenvalues();
  std::complex<double> product = 1.0;
  for (Eigen::Index i = 0; i < mu.size(); ++i) {
    product *= 1.0 + mu(i);
    if (std::abs(mu(i).imag()) > 1e-12 * std::abs(mu(i)) && std::abs(mu(i)) > 1.0) ++t.unstable_complex;
  }
  t.doubling = product.real();
  for (const ClearanceMetrics& c : orbit.clearances) {
    t.entries.push_back(c.entries_upper);
    t.entries.push_back(c.entries_lower);
  }
  return t;
}

// Which event separates two sets of tests, the smooth ones first.
std::vector<BranchEvent> EventsBetween(const Tests& a, const Tests& b) {
  std::vector<BranchEvent> events;
  if ((a.fold > 0.0) != (b.fold > 0.0)) events.push_back(BranchEvent::kFold);
  if ((a.doubling > 0.0) != (b.doubling > 0.0)) events.push_back(BranchEvent::kPeriodDoubling);
  if (a.unstable_complex != b.unstable_complex) events.push_back(BranchEvent::kNeimarkSacker);
  if (a.entries != b.entries) events.push_back(BranchEvent::kGrazing);
  return events;
}

bool Differs(BranchEvent event, const Tests& a, const Tests& b) {
  const std::vector<BranchEvent> events = EventsBetween(a, b);
  return std::find(events.begin(), events.end(), event) != events.end();
}

class Tracer {
 public:
  Tracer(const SystemContinuationSpec& spec, SystemBranch* branch, int k, double length,
         const CancellationToken* cancel, const SystemBranchCallback& on_point)
      : spec_(spec), branch_(branch), k_(k), length_(length), cancel_(cancel), on_point_(on_point) {}

  // The accepted point: its orbit described, its tests.
  struct Node {
    Vector y, tangent;
    Corrected corrected;
    SystemSteadyResult orbit;
    Tests tests;
  };

  RunOutcome Describe(const Vector& y, const Vector& tangent, const Corrected& c, Node* node) {
    node->y = y;
    node->tangent = tangent;
    node->corrected = c;
    node->orbit = SystemSteadyResult{};
    const SystemModel at = SystemAt(spec_.system, spec_.parameter, branch_->ParameterOf(y));
    auto propagator = internal::MakeSystemPropagator(at, spec_.steady.solver);
    internal::SystemPhaseState phase;
    const Vector z = branch_->StateOf(y);
    const int n = spec_.system.size();
    phase.q = z.head(n);
    phase.v = z.tail(n);
    phase.region = propagator->dynamics().RegionOf(phase.q, phase.v);
    const RunOutcome outcome = internal::DescribeSystemOrbit(
        propagator.get(), length_, k_, &phase, true, cancel_, &node->orbit,
        &node->orbit.strobe_states);
    if (outcome != RunOutcome::kCompleted) return outcome;
    node->orbit.outcome = SteadyOutcome::kConverged;
    node->orbit.multiplicity = k_;
    node->orbit.periods_to_converge = c.iterations;
    node->orbit.duration_s = k_ * at.Period();
    node->tests = TestsAt(tangent, c.linearization.monodromy, node->orbit);
    return RunOutcome::kCompleted;
  }

  void Report(const Node& node, BranchEvent event) {
    SystemBranchPoint point;
    point.index = reported_++;
    point.value = branch_->ParameterOf(node.y);
    point.orbit = node.orbit;
    point.event = event;
    if (event == BranchEvent::kPeriodDoubling) FindDoubledBranch(node, &point);
    on_point_(point);
  }

  // The start of the period-2k branch at the doubling at `node` (system_doubling.h).
  void FindDoubledBranch(const Node& node, SystemBranchPoint* point) {
    const Eigen::Index d = node.corrected.linearization.monodromy.rows();
    const Vector unit = branch_->Scale(Vector::Ones(d), 0.0).head(d);  // the scale per entry
    const std::optional<internal::DoubledStart> start = internal::FindDoubledSystemOrbit(
        spec_, k_, node.corrected.linearization.monodromy, branch_->StateOf(node.y),
        branch_->ParameterOf(node.y), unit, cancel_);
    if (!start) return;
    point->doubled_branch_start = start->state;
    point->doubled_branch_value = start->value;
  }
  std::size_t reported() const { return reported_; }

  // Every event between two accepted points located, then reported in branch order (up
  // to `max_points` points in all).
  RunOutcome ReportEvents(const Node& from, const Node& to, double step, std::size_t max_points) {
    struct Found {
      double s;
      BranchEvent event;
      Node node;
    };
    std::vector<Found> found;
    for (const BranchEvent event : EventsBetween(from.tests, to.tests)) {
      std::optional<Node> located;
      double at = step;
      const RunOutcome outcome = Locate(event, from, to, step, &located, &at);
      if (outcome != RunOutcome::kCompleted) return outcome;
      found.push_back({at, event, std::move(*located)});
    }
    std::stable_sort(found.begin(), found.end(),
                     [](const Found& a, const Found& b) { return a.s < b.s; });
    for (const Found& f : found) {
      if (reported_ >= max_points) break;
      Report(f.node, f.event);
    }
    return RunOutcome::kCompleted;
  }

  // Bisection on the arclength s in (0, step) from `from` for where `event`'s test changes.
  // `located` is the first point found past the change, and `at` its arclength.
  RunOutcome Locate(BranchEvent event, const Node& from, const Node& to, double step,
                    std::optional<Node>* located, double* at) {
    double low = 0.0, high = step;
    std::optional<Node> best;
    for (int i = 0; i < kLocateIterations; ++i) {
      const double s = 0.5 * (low + high);
      RunOutcome outcome = RunOutcome::kCompleted;
      const std::optional<Corrected> c = branch_->Correct(from.y + s * from.tangent, from.tangent,
                                                          cancel_, &outcome, step);
      if (outcome == RunOutcome::kCancelled) return outcome;
      if (!c) break;  // a corrector failure inside: report at the better end found so far
      Node trial;
      const Vector t = branch_->Tangent(c->linearization.jacobian, from.tangent);
      outcome = Describe(c->y, t, *c, &trial);
      if (outcome != RunOutcome::kCompleted) return outcome;
      if (Differs(event, from.tests, trial.tests)) {
        high = s;
        *at = s;
        best = std::move(trial);
      } else {
        low = s;
      }
    }
    if (!best) *at = step;
    *located = best ? std::move(best) : std::optional<Node>(to);
    return RunOutcome::kCompleted;
  }

 private:
  const SystemContinuationSpec& spec_;
  SystemBranch* branch_;
  const int k_;
  const double length_;
  const CancellationToken* cancel_;
  const SystemBranchCallback& on_point_;
  std::size_t reported_ = 0;
};

// The branch's first point: the steady state at the start polished at fixed lambda (the
// tangent e_lambda holds it) and described. False when it does not correct (`outcome`
// says whether a map failed).
bool StartNode(const SystemContinuationSpec& spec, const SystemSteadyResult& first,
               SystemBranch* branch, Tracer* tracer, const CancellationToken* cancel,
               Tracer::Node* node, RunOutcome* outcome) {
  const int d = branch->dimension();
  const std::vector<double>& strobe = first.strobe_states.back();
  const Vector z0 = Eigen::Map<const Vector>(strobe.data(), d);
  Vector along = Vector::Zero(d + 1);
  along(d) = spec.stop > spec.start ? 1.0 : -1.0;
  const std::optional<Corrected> c =
      branch->Correct(branch->Scale(z0, spec.start), along, cancel, outcome, spec.max_step);
  if (!c) return false;
  *outcome = tracer->Describe(c->y, branch->Tangent(c->linearization.jacobian, along), *c, node);
  return *outcome == RunOutcome::kCompleted;
}

BranchEnd EndOf(RunOutcome outcome) {
  return outcome == RunOutcome::kCancelled ? BranchEnd::kCancelled : BranchEnd::kSolverFailure;
}

}  // namespace

void SystemShootingOptions::CheckInto(ViolationCollector* v, int coordinates) const {
  internal::CheckSystemStart(v, solver, guess_q, guess_v, coordinates);
  v->RequireIntInRange("options.multiplicity", multiplicity, 1, internal::kMaxShootingMultiplicity);
  v->RequireIntInRange("options.max_iterations", max_iterations, 1, 1000);
  v->RequireInRange("options.tolerance", tolerance, 1e-15, 1e-2, true);
}

SystemSteadyResult FindSystemPeriodicOrbit(const SystemModel& system,
                                           const SystemShootingOptions& options,
                                           const CancellationToken* cancel) {
  internal::ValidateSystemRun(system, options);
  const auto started = std::chrono::steady_clock::now();
  // The continuation's machinery at a fixed frequency: the parameter axis only scales.
  SystemContinuationSpec spec;
  spec.system = system;
  spec.steady.solver = options.solver;
  spec.start = system.forcing.frequency_hz;
  spec.stop = 2.0 * spec.start;
  const double length = SystemLengthScale(system);
  auto propagator = internal::MakeSystemPropagator(system, options.solver);
  SystemBranch branch(spec, options.multiplicity, length,
                      internal::FastestNaturalRate(propagator->dynamics()));
  const SystemBranchCallback none = [](const SystemBranchPoint&) {};
  Tracer tracer(spec, &branch, options.multiplicity, length, cancel, none);
  const int n = system.size();
  const Eigen::Index d = 2 * static_cast<Eigen::Index>(n);
  Vector z(d);
  z << internal::SystemEntries(options.guess_q, n), internal::SystemEntries(options.guess_v, n);
  Vector along = Vector::Zero(d + 1);
  along(d) = 1.0;  // holds the frequency
  RunOutcome outcome = RunOutcome::kCompleted;
  const std::optional<Corrected> c =
      branch.Correct(branch.Scale(z, spec.start), along, cancel, &outcome,
                     std::numeric_limits<double>::infinity(), options.max_iterations,
                     options.tolerance);
  SystemSteadyResult result;
  auto finish = [&]() {
    result.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return result;
  };
  if (!c) {
    result.outcome = outcome == RunOutcome::kCancelled      ? SteadyOutcome::kCancelled
                     : outcome == RunOutcome::kSolverFailure ? SteadyOutcome::kSolverFailure
                                                             : SteadyOutcome::kNotConverged;
    result.message = outcome == RunOutcome::kCompleted
                         ? "Newton did not converge within " +
                               std::to_string(options.max_iterations) +
                               " iterations from this guess"
                         : branch.failure();
    return finish();
  }
  Tracer::Node node;
  outcome = tracer.Describe(c->y, along, *c, &node);
  if (outcome != RunOutcome::kCompleted) {
    result.outcome = outcome == RunOutcome::kCancelled ? SteadyOutcome::kCancelled
                                                       : SteadyOutcome::kSolverFailure;
    result.message = branch.failure();
    return finish();
  }
  result = std::move(node.orbit);
  return finish();
}

void ValidateSystemContinuation(const SystemContinuationSpec& spec) {
  ValidateSystem(spec.system);
  ViolationCollector violations;
  spec.CheckInto(&violations);
  violations.ThrowIfAny();
  for (const auto& [field, value] : {std::pair{"continuation.start", spec.start},
                                     std::pair{"continuation.stop", spec.stop}}) {
    if (const std::optional<std::string> why = SystemInvalidAt(spec, value)) {
      violations.Add(field, FormatDouble(value), "a value where the system is valid: " + *why);
    }
  }
  violations.ThrowIfAny();
}

ContinuationSummary ContinueSystem(const SystemContinuationSpec& spec,
                                   const CancellationToken* cancel,
                                   const SystemBranchCallback& on_point) {
  ValidateSystemContinuation(spec);

  const auto started = std::chrono::steady_clock::now();
  ContinuationSummary summary;
  auto finish = [&](BranchEnd end, std::string message, std::size_t points) {
    summary.end = end;
    summary.message = std::move(message);
    summary.points = points;
    summary.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return summary;
  };

  const SystemModel at_start = SystemAt(spec.system, spec.parameter, spec.start);
  const SystemSteadyResult first = SolveSystemSteadyState(at_start, spec.steady, cancel);
  if (first.outcome == SteadyOutcome::kCancelled) return finish(BranchEnd::kCancelled, first.message, 0);
  if (!first.converged()) {
    return finish(BranchEnd::kNoStartingOrbit,
                  "no steady state at the start (" + first.message + ")", 0);
  }
  const int k = first.multiplicity;
  summary.multiplicity = k;
  const double length = SystemLengthScale(spec.system);
  auto dynamics_propagator = internal::MakeSystemPropagator(at_start, spec.steady.solver);
  SystemBranch branch(spec, k, length, internal::FastestNaturalRate(dynamics_propagator->dynamics()));
  Tracer tracer(spec, &branch, k, length, cancel, on_point);

  Tracer::Node node;
  RunOutcome outcome = RunOutcome::kCompleted;
  if (!StartNode(spec, first, &branch, &tracer, cancel, &node, &outcome)) {
    if (outcome != RunOutcome::kCompleted) return finish(EndOf(outcome), branch.failure(), 0);
    return finish(BranchEnd::kNoStartingOrbit, "the start's orbit does not correct", 0);
  }
  tracer.Report(node, BranchEvent::kNone);
  std::optional<Corrected> c;

  double step = spec.initial_step;
  while (tracer.reported() < static_cast<std::size_t>(spec.max_points)) {
    if (IsCancelled(cancel)) {
      return finish(BranchEnd::kCancelled, "cancelled by the caller", tracer.reported());
    }
    outcome = RunOutcome::kCompleted;
    c = branch.Correct(node.y + step * node.tangent, node.tangent, cancel, &outcome, step);
    if (outcome == RunOutcome::kCancelled) {
      return finish(BranchEnd::kCancelled, "cancelled by the caller", tracer.reported());
    }
    if (!c) {
      step *= 0.5;
      if (step < spec.min_step) {
        return finish(BranchEnd::kStepTooSmall,
                      "the corrector failed at the smallest step near " +
                          FormatDouble(branch.ParameterOf(node.y)),
                      tracer.reported());
      }
      continue;
    }
    if (!branch.Inside(branch.ParameterOf(c->y))) {
      return finish(BranchEnd::kLeftInterval, "", tracer.reported());
    }
    Tracer::Node next;
    outcome = tracer.Describe(c->y, branch.Tangent(c->linearization.jacobian, node.tangent), *c,
                              &next);
    if (outcome != RunOutcome::kCompleted) {
      return finish(EndOf(outcome), branch.failure(), tracer.reported());
    }
    outcome = tracer.ReportEvents(node, next, step, static_cast<std::size_t>(spec.max_points));
    if (outcome != RunOutcome::kCompleted) {
      return finish(EndOf(outcome), branch.failure(), tracer.reported());
    }
    if (tracer.reported() >= static_cast<std::size_t>(spec.max_points)) break;
    tracer.Report(next, BranchEvent::kNone);
    if (c->iterations <= 2) step = std::min(2.0 * step, spec.max_step);
    if (c->iterations >= 6) step *= 0.5;
    node = std::move(next);
  }
  return finish(BranchEnd::kMaxPoints, "", tracer.reported());
}

}  // namespace gearrattle::core
