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

// The orbit walk the options ask for; the multipliers only where `floquet_allowed`.
internal::OrbitWalk OrbitWalkOf(const SteadyStateOptions& options, bool floquet_allowed) {
  return {.samples_per_period = options.samples_per_period,
          .keep_samples = options.keep_orbit_samples,
          .with_floquet = floquet_allowed && options.compute_floquet,
          .with_envelopes = options.compute_envelopes};
}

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

// When a transient period is walked as the orbit (with the observer: samples, turning
// points, tangent, powers) instead of plainly. A steady state ends at the first period n
// whose end x_n repeats x_(n-1); the orbit pass would then walk one more period from x_n,
// the same orbit to the strobe tolerance. Walking the period that is likely to be that
// n-th one as the orbit saves the extra period: for the paper's cases, which settle in
// the first period, one of three. A forecast that misses costs the observer's extra work
// on that period (three to four plain periods), one that is not made costs nothing, so
// forecasts are cautious and limited to kMaxMisses.
//
// The forecast: the next move is the last one times the map's contraction, estimated by
// the larger of the last two ratios of moves, and never below the slowest contraction the
// damping allows. A period's monodromy has det = exp(-int c(t) dt / m) (the saltations
// of a switch have det 1), so its larger multiplier is at least exp(-c_max T / (2 m));
// that bound alone decides the second period, the first that can end the iteration.
//
// The exact solver's walked period ends where a plain one does, to the bit (its arcs end
// at the same switch searches: ArcScanner::StrideOverQuietStretch; a split at a turning
// point that only the walk makes is on a piece that provably cannot separate:
// ArcScanner::PenetrationCannotVanish), so the strobe points,
// the period counts and everything after are those of plain iteration. Not CVODE: its
// orbit period integrates more than the map does (five root functions that end steps at
// the extrema, the variational equations, the quadratures) and so takes other steps,
// ending where the plain map does only to its error: seen, 9e-14 m away on GSND 0.5
// against the strobe tolerance of 1e-13 m (with the variational equations then still in
// the error test), which would change the period counts.
class OrbitForecast {
 public:
  OrbitForecast(const internal::StrobeTest<State>& test, double tolerance,
                double slowest_contraction, bool enabled)
      : test_(test), tolerance_(tolerance), floor_(slowest_contraction), enabled_(enabled) {}

  // Whether period n (from x_n, given, to x_(n+1)) should be walked as the orbit.
  bool ShouldWalk(int n, const State& x_n) {
    if (n > 0) {
      moves_[0] = moves_[1];
      moves_[1] = moves_[2];
      moves_[2] = test_.distance(x_n, last_);
    }
    last_ = x_n;
    if (!enabled_ || n == 0 || misses_ >= kMaxMisses) return false;
    double contraction = floor_;
    if (n >= 3) contraction = std::max({contraction, moves_[2] / moves_[1], moves_[1] / moves_[0]});
    if (n == 2) contraction = std::max(contraction, moves_[2] / moves_[1]);
    return contraction < 1.0 && moves_[2] * contraction < kMargin * tolerance_;
  }
  void Missed() { ++misses_; }

 private:
  static constexpr int kMaxMisses = 2;
  // The forecast move must fall this far below the tolerance: the moves of a map with
  // complex or nearly equal multipliers do not shrink by one ratio.
  static constexpr double kMargin = 0.25;
  const internal::StrobeTest<State>& test_;
  const double tolerance_, floor_;
  const bool enabled_;
  State last_;
  double moves_[3] = {0.0, 0.0, 0.0};  // the last three moves, the latest last
  int misses_ = 0;
};

// The stroboscopic iteration of a steady state: strobe points x_0 (the initial state),
// x_1, ... (only the last 2 k_max are kept), each period advanced plainly or, when the
// forecast picks it, walked as the orbit into *walked; *walked_period is the index of the
// last period when it was walked, else -1.
internal::StrobeIteration<State> IterateStrobesWithForecast(
    const Model& model, const SteadyStateOptions& options, internal::Propagator* propagator,
    internal::PhaseState* phase_state, const CancellationToken* cancel,
    SteadyStateResult* walked, int* walked_period) {
  const double period = model.Period();
  const double x_tolerance = options.EffectiveTolerance();
  const internal::StrobeTest<State> test = internal::GearPairStrobeTest(
      x_tolerance, x_tolerance * model.NaturalFrequency(), model.NaturalFrequency());
  const double damping = std::max({model.DampingIn(Region::kDrivingContact),
                                    model.DampingIn(Region::kDrivenContact),
                                    model.DampingIn(Region::kFreeFlight)});
  OrbitForecast forecast(test, x_tolerance, std::exp(-damping * period / (2.0 * model.mass_kg)),
                         options.solver.kind == SolverKind::kExact);
  return internal::IterateStrobes(
      options.initial_state, options.max_periods, options.max_multiplicity, test,
      [&](int n, State* state, bool* /*restart: never, plain iteration*/) {
        if (*walked_period >= 0) forecast.Missed();
        *walked_period = -1;
        RunOutcome outcome;
        if (forecast.ShouldWalk(n, *state)) {
          *walked_period = n;
          outcome = internal::WalkOrbit(model, propagator, 1, OrbitWalkOf(options, true),
                                        phase_state, walked, cancel);
        } else {
          outcome = propagator->Advance(n, 0.0, period, phase_state, nullptr, cancel);
        }
        *state = phase_state->state;
        return outcome;
      });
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
  internal::PhaseState phase_state{
      options.initial_state,
      internal::InitialRegion(model, options.initial_state, model.phase_rad)};

  // `walked` holds the orbit of the period last walked as one (OrbitForecast), the
  // period from x_(walked_period) to the next strobe point.
  SteadyStateResult walked;
  int walked_period = -1;
  const internal::StrobeIteration<State> iterated = IterateStrobesWithForecast(
      model, options, propagator.get(), &phase_state, cancel, &walked, &walked_period);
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

  // The orbit: the period that ended at t = n T when it was walked as one and the orbit
  // repeats every period, else k periods from t = n T; times from the orbit's start.
  RunOutcome walk_outcome = RunOutcome::kCompleted;
  if (result.converged() && k == 1 && walked_period == n - 1) {
    result.metrics = std::move(walked.metrics);
    result.orbit = std::move(walked.orbit);
    result.orbit_events = std::move(walked.orbit_events);
    result.floquet = walked.floquet;
  } else {
    walk_outcome = internal::WalkOrbit(model, propagator.get(), k,
                                       OrbitWalkOf(options, result.converged()), &phase_state,
                                       &result, cancel);
  }
  if (walk_outcome != RunOutcome::kCompleted) {
    result.outcome = FromRunOutcome(walk_outcome);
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
