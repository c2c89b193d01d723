#include "gearrattle/steady_state.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <sstream>

#include "gearrattle/input_error.h"
#include "averaged_orbit.h"
#include "orbit_pass.h"
#include "period_detection.h"
#include "propagator.h"

namespace gearrattle::core {
namespace {

// Default strobe tolerances (see SteadyStateOptions::x_tolerance_m).
constexpr double kExactTolerance = 1e-17;
constexpr double kCvodeTolerance = 1e-13;

}  // namespace

void SteadyStateOptions::CheckInto(ViolationCollector* v) const {
  const SteadyStateOptions& o = *this;
  o.solver.CheckInto(v);
  v->RequireFinite("model.initial_state.x_m", o.initial_state.x_m);
  v->RequireFinite("model.initial_state.v_m_s", o.initial_state.v_m_s);
  v->RequireIntInRange("options.max_periods", o.max_periods, 2, 10000000);
  v->RequireIntInRange("options.max_multiplicity", o.max_multiplicity, 1, 64);
  if (o.x_tolerance_m != 0.0) {
    v->RequireInRange("options.x_tolerance_m", o.x_tolerance_m, 1e-20, 1e-6, true);
  }
  v->RequireIntInRange("options.samples_per_period", o.samples_per_period, 1, 10000000);
  v->RequireIntInRange("options.average_periods", o.average_periods,
                       internal::kAveragingBatches, 10000000);
  v->RequireIntInRange("options.average_transient_periods", o.average_transient_periods, 0,
                       10000000);
}

void ValidateSteadyState(const Model& model, const SteadyStateOptions& options) {
  ValidateModel(model);
  ViolationCollector violations;
  options.CheckInto(&violations);
  violations.ThrowIfAny();
}

namespace {

SteadyOutcome FromRunOutcome(RunOutcome outcome) {
  return outcome == RunOutcome::kCancelled ? SteadyOutcome::kCancelled
                                           : SteadyOutcome::kSolverFailure;
}

// The averaged basis: average_transient_periods more, then batches of a multiple of k
// periods (so that a periodic orbit's batches are identical) from where the walked orbit
// ended; the walked orbit's envelopes, samples and events stay for diagnosis.
RunOutcome Average(const Model& model, const SteadyStateOptions& options, int k,
                   internal::Propagator* propagator, internal::PhaseState* phase_state,
                   const CancellationToken* cancel, SteadyStateResult* result) {
  for (int p = 0; p < options.average_transient_periods; ++p) {
    const RunOutcome outcome =
        propagator->Advance(p, 0.0, model.Period(), phase_state, nullptr, cancel);
    if (outcome != RunOutcome::kCompleted) return outcome;
  }
  const int batch_periods =
      std::max(1, options.average_periods / (internal::kAveragingBatches * k)) * k;
  internal::AveragedOrbit averaged;
  const RunOutcome outcome = internal::AverageOrbit(
      model, propagator, batch_periods,
      std::min(options.samples_per_period, internal::kAveragingSamplesPerPeriod), phase_state,
      cancel, &averaged);
  if (outcome != RunOutcome::kCompleted) return outcome;
  averaged.metrics.x_envelope = std::move(result->metrics.x_envelope);
  averaged.metrics.a_envelope = std::move(result->metrics.a_envelope);
  result->metrics = std::move(averaged.metrics);
  result->metrics_basis = MetricsBasis::kAveraged;
  result->averaged_periods = averaged.periods;
  result->uncertainty = averaged.uncertainty;
  return RunOutcome::kCompleted;
}

}  // namespace

std::string_view ToString(SteadyOutcome outcome) {
  switch (outcome) {
    case SteadyOutcome::kConverged: return "converged";
    case SteadyOutcome::kNotConverged: return "not_converged";
    case SteadyOutcome::kSolverFailure: return "solver_failure";
    case SteadyOutcome::kCancelled: return "cancelled";
  }
  return "unknown";
}

double SteadyStateOptions::EffectiveTolerance() const {
  if (x_tolerance_m != 0.0) return x_tolerance_m;
  return solver.kind == SolverKind::kExact ? kExactTolerance : kCvodeTolerance;
}

bool SteadyStateOptions::IsValid(std::string* error) const {
  ViolationCollector v;
  CheckInto(&v);
  if (!v.empty() && error != nullptr) *error = InvalidInputError(v.violations()).what();
  return v.empty();
}

std::string SteadyStateResult::BriefReport() const {
  std::ostringstream out;
  out << "steady state " << ToString(outcome);
  if (converged()) {
    out << " after " << periods_to_converge << " periods, multiplicity " << multiplicity
        << ", " << ToString(metrics.status) << ", x in [" << metrics.x_min_m << ", "
        << metrics.x_max_m << "] m, entries " << metrics.entries_driving << "/"
        << metrics.entries_driven;
  }
  if (!message.empty()) out << " (" << message << ")";
  return out.str();
}

SteadyStateResult SolveSteadyState(const Model& model, const SteadyStateOptions& options,
                                   const CancellationToken* cancel) {
  ValidateSteadyState(model, options);

  const auto started = std::chrono::steady_clock::now();
  SteadyStateResult result;
  auto finish = [&](SteadyStateResult& r) -> SteadyStateResult& {
    r.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return r;
  };

  auto propagator = internal::MakePropagator(model, options.solver);
  const double period = model.Period();
  const double x_tolerance = options.EffectiveTolerance();
  const double v_tolerance = x_tolerance * model.NaturalFrequency();
  internal::PhaseState phase_state{
      options.initial_state,
      internal::InitialRegion(model, options.initial_state, model.phase_rad)};

  // Strobe points x_0 (the initial state), x_1, ...; only the last 2 k_max are kept.
  const internal::StrobeIteration<State> iterated = internal::IterateStrobes(
      options.initial_state, options.max_periods, options.max_multiplicity,
      internal::GearPairStrobeTest(x_tolerance, v_tolerance, model.NaturalFrequency()),
      [&](int n, State* state, bool* /*restart: never, plain iteration*/) {
        const RunOutcome outcome = propagator->Advance(n, 0.0, period, &phase_state, nullptr, cancel);
        *state = phase_state.state;
        return outcome;
      });
  if (iterated.outcome != RunOutcome::kCompleted) {
    result.outcome = FromRunOutcome(iterated.outcome);
    result.message = iterated.outcome == RunOutcome::kCancelled ? "cancelled by the caller"
                                                                : propagator->failure_message();
    result.periods_to_converge = -1;
    result.statistics = propagator->statistics();
    return finish(result);
  }
  const std::deque<State>& history = iterated.history;
  const int multiplicity = iterated.multiplicity;
  const int n = iterated.periods;

  const int k = multiplicity > 0 ? multiplicity : 1;
  if (multiplicity > 0) {
    result.outcome = SteadyOutcome::kConverged;
    result.periods_to_converge = n;
    result.multiplicity = multiplicity;
  } else {
    result.outcome = SteadyOutcome::kNotConverged;
    result.message = "no period-k repetition (k <= " + std::to_string(options.max_multiplicity) +
                     ") within " + std::to_string(options.max_periods) +
                     " periods: chaos, quasi-periodic motion or a long transient (the Lyapunov "
                     "exponents tell which)";
  }
  for (int j = k - 1; j >= 0; --j) {
    result.poincare_points.push_back(history[history.size() - 1 - j]);
  }

  // The orbit: k periods from t = n T, with times measured from there.
  const RunOutcome walked =
      internal::WalkOrbit(model, propagator.get(), k, options.samples_per_period,
                          options.keep_orbit_samples, result.converged() && options.compute_floquet,
                          &phase_state, &result,
                          cancel);
  if (walked != RunOutcome::kCompleted) {
    result.outcome = FromRunOutcome(walked);
  } else if (!result.converged() || options.basis == MetricsBasis::kAveraged) {
    const RunOutcome averaged = Average(model, options, k, propagator.get(), &phase_state, cancel, &result);
    if (averaged != RunOutcome::kCompleted) {
      result.outcome = FromRunOutcome(averaged);
      result.message = averaged == RunOutcome::kCancelled ? "cancelled by the caller"
                                                          : propagator->failure_message();
    }
  }
  result.statistics = propagator->statistics();
  return finish(result);
}

}  // namespace gearrattle::core
