// Steady state by the stroboscopic (Poincare) map at t = n T.
#pragma once

#include <string>
#include <vector>

#include "gearrattle/cancellation.h"
#include "gearrattle/floquet.h"
#include "gearrattle/input_error.h"
#include "gearrattle/model.h"
#include "gearrattle/orbit_metrics.h"
#include "gearrattle/solver_options.h"
#include "gearrattle/trajectory.h"

namespace gearrattle::core {

struct SteadyStateOptions {
  SolverOptions solver;
  State initial_state;  // at t = 0; part of the answer where attractors coexist

  // Periods integrated at most before giving up with kNotConverged.
  int max_periods = 2000;
  // Largest period multiplicity k searched (period-k orbits: subharmonics).
  int max_multiplicity = 16;
  // Converged with multiplicity k at period n >= 2 when, for k consecutive strobe
  // points, |x_n - x_(n-k)| < x_tolerance and |v_n - v_(n-k)| < x_tolerance * w_n.
  // 0 selects the solver's default: 1e-17 m for the exact solver (a few hundred ulps
  // of b: the exact map converges to the last bits) and 1e-13 m for CVODE, whose
  // per-period error sits far above that. No-contact orbits are only neutrally stable in
  // x (nothing restores the position in free flight), so CVODE's per-period error of a
  // few 1e-12 m never decays there: give such runs a looser tolerance (1e-11 m).
  double x_tolerance_m = 0.0;

  // Density of the orbit samples returned (per forcing period) and used for the RMS.
  int samples_per_period = 2048;
  // Keep the orbit samples in the result (the metrics are computed either way).
  bool keep_orbit_samples = true;
  // The Floquet multipliers of a converged orbit (the tangent carried along the metrics
  // pass; docs/performance.md has its cost). Services always compute them: a cached
  // result must hold everything a request can ask for.
  bool compute_floquet = true;
  // The envelopes (OrbitMetrics::x_envelope, a_envelope: every local extremum of x and
  // a). They are most of the exact solver's work on an orbit with contact (every turning
  // point of the ringing searched to a few ulps), so they are computed only when asked
  // for; without them the other metrics come out the same to the bit. Services always
  // compute them, as the multipliers.
  bool compute_envelopes = false;
  // Motion that does not repeat (docs/rattle.md, "Averaged metrics"): when no period-k
  // repetition is found within max_periods, or always with basis kAveraged, the metrics
  // are averaged over average_periods periods (rounded down to whole batches of k) that
  // follow average_transient_periods more, with a standard error by batch means.
  MetricsBasis basis = MetricsBasis::kPeriodic;  // kPeriodic: averaged only when needed
  int average_periods = 1000;
  int average_transient_periods = 0;

  bool IsValid(std::string* error) const;
  // Records every violation (field names "options.*", "model.initial_state.*",
  // "model.solver.*").
  void CheckInto(ViolationCollector* violations) const;
  double EffectiveTolerance() const;
};

enum class SteadyOutcome {
  kConverged,
  kNotConverged,  // no period-k repetition within max_periods (chaos or slow decay)
  kSolverFailure,
  kCancelled,
};
std::string_view ToString(SteadyOutcome outcome);

struct SteadyStateResult {
  SteadyOutcome outcome = SteadyOutcome::kNotConverged;
  std::string message;
  int periods_to_converge = -1;  // n at which the criterion held
  int multiplicity = -1;         // k
  // The k strobe points of the orbit, ending with the state at t = n T.
  std::vector<State> poincare_points;
  // Metrics over the orbit: the k periods that follow t = n T, or, for a period-1 orbit
  // of the exact solver that settled within the period it walked as the orbit, the
  // period that ended there (the two agree to the strobe tolerance; steady_state.cc,
  // OrbitForecast). For a motion that did not converge, the last period reached, for
  // diagnosis.
  OrbitMetrics metrics;
  // kAveraged: `metrics` are averages over `averaged_periods` periods after the orbit
  // above (its envelopes, samples and events stay those of the walked k periods; the
  // impact velocity lists are empty), `uncertainty` their standard errors.
  MetricsBasis metrics_basis = MetricsBasis::kPeriodic;
  int averaged_periods = 0;
  MetricsUncertainty uncertainty;
  // The multipliers of the orbit's k-period monodromy (exact: closed-form arcs and
  // saltations); computed for a converged orbit only.
  FloquetAnalysis floquet;
  // Orbit samples, times relative to the start of the orbit (see metrics): k *
  // samples_per_period + 1 samples, the last at k T.
  SampleBlock orbit;
  std::vector<ContactEvent> orbit_events;  // times relative to the orbit start
  SolverStatistics statistics;
  double wall_time_s = 0.0;

  bool converged() const { return outcome == SteadyOutcome::kConverged; }
  std::string BriefReport() const;
};

// Throws InvalidInputError naming every bad field of the model and the options.
// SolveSteadyState() calls it first; services call it before queueing a request.
void ValidateSteadyState(const Model& model, const SteadyStateOptions& options);

// Throws InvalidInputError on an invalid model or options.
SteadyStateResult SolveSteadyState(const Model& model, const SteadyStateOptions& options,
                                   const CancellationToken* cancel = nullptr);

}  // namespace gearrattle::core
