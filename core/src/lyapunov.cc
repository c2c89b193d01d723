#include "gearrattle/lyapunov.h"

#include <chrono>
#include <cmath>
#include <deque>

#include "attractor_verdict.h"
#include "gearrattle/steady_state.h"
#include "period_detection.h"
#include "propagator.h"
#include "tangent.h"
#include "validate_run.h"

namespace gearrattle::core {

void LyapunovOptions::CheckInto(ViolationCollector* v) const {
  solver.CheckInto(v);
  v->RequireFinite("model.initial_state.x_m", initial_state.x_m);
  v->RequireFinite("model.initial_state.v_m_s", initial_state.v_m_s);
  v->RequireIntInRange("options.transient_periods", transient_periods, 0, 100000000);
  // Two halves of at least one period each, for the uncertainty.
  v->RequireIntInRange("options.periods", periods, 2, 100000000);
  v->RequireIntInRange("options.strobe_points", strobe_points, 0, periods);
  v->RequireIntInRange("options.max_multiplicity", max_multiplicity, 1, 64);
}

std::string_view ToString(AttractorVerdict verdict) {
  switch (verdict) {
    case AttractorVerdict::kPeriodic: return "periodic";
    case AttractorVerdict::kQuasiPeriodic: return "quasi_periodic";
    case AttractorVerdict::kChaotic: return "chaotic";
    case AttractorVerdict::kNotSettled: return "not_settled";
  }
  return "unknown";
}

namespace {

// The tangent map of one period (exact: arcs and saltations) and the time in contact.
class PeriodTangent : public internal::TangentAccumulator {
 public:
  void OnArc(Region region, double t_begin, double t_end) override {
    if (region != Region::kFreeFlight) contact_time_ += t_end - t_begin;
  }
  double contact_time() const { return contact_time_; }

 private:
  double contact_time_ = 0.0;
};

// Running sums of ln r11 (the stretching of the frame's first vector) and ln|det J| over
// the periods averaged: exponent 1 is the first's mean rate, exponent 2 the rest.
struct StretchSums {
  double first = 0.0;
  double determinant = 0.0;
};

// Applies one period's Jacobian J = e^L m to the unit vector q and re-normalises it (QR
// of a 2x2 frame: q's stretching is r11, and r22 = |det J| / r11 follows from the
// determinant, which the arcs give to full relative precision even when J is far from
// orthogonal).
void Stretch(const internal::ScaledMatrix2& jacobian, double q[2], StretchSums* sums) {
  const internal::Matrix2& m = jacobian.m;
  const double b0 = m.a11 * q[0] + m.a12 * q[1];
  const double b1 = m.a21 * q[0] + m.a22 * q[1];
  const double r11 = std::hypot(b0, b1);
  q[0] = b0 / r11;
  q[1] = b1 / r11;
  sums->first += std::log(r11) + jacobian.log_scale;
  sums->determinant += jacobian.LogDeterminant();
}

std::array<double, 2> Exponents(const StretchSums& sums, double time) {
  return {sums.first / time, (sums.determinant - sums.first) / time};
}

}  // namespace

LyapunovResult ComputeLyapunov(const Model& model, const LyapunovOptions& options,
                               const CancellationToken* cancel) {
  internal::ValidateRun(model, options);

  const auto started = std::chrono::steady_clock::now();
  LyapunovResult result;
  auto propagator = internal::MakePropagator(model, options.solver);
  const double period = model.Period();
  internal::PhaseState phase_state{
      options.initial_state, internal::InitialRegion(model, options.initial_state, model.phase_rad)};
  auto finish = [&](RunOutcome outcome) {
    result.outcome = outcome;
    if (outcome == RunOutcome::kCancelled) result.message = "cancelled by the caller";
    if (outcome == RunOutcome::kSolverFailure) result.message = propagator->failure_message();
    result.final_state = phase_state.state;
    result.statistics = propagator->statistics();
    result.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return result;
  };

  std::int64_t n = 0;
  for (; n < options.transient_periods; ++n) {
    const RunOutcome outcome = propagator->Advance(n, 0.0, period, &phase_state, nullptr, cancel);
    if (outcome != RunOutcome::kCompleted) return finish(outcome);
  }

  SteadyStateOptions tolerance_of;  // the repetition test of a converged steady state
  tolerance_of.solver = options.solver;
  const double x_tolerance = tolerance_of.EffectiveTolerance();
  const std::size_t history_size = 2 * static_cast<std::size_t>(options.max_multiplicity);
  std::deque<State> history;

  double q[2] = {1.0, 0.0};
  StretchSums sums, first_half;
  double contact_time = 0.0;
  const int half = options.periods / 2;
  PeriodTangent tangent;
  for (int i = 0; i < options.periods; ++i, ++n) {
    tangent = PeriodTangent{};
    const RunOutcome outcome = propagator->Advance(n, 0.0, period, &phase_state, &tangent, cancel);
    if (outcome != RunOutcome::kCompleted) return finish(outcome);
    Stretch(tangent.monodromy(), q, &sums);
    contact_time += tangent.contact_time();
    if (i + 1 == half) first_half = sums;
    history.push_back(phase_state.state);
    if (history.size() > history_size) history.pop_front();
    if (options.periods - i <= options.strobe_points) result.strobe_points.push_back(phase_state.state);
  }

  result.periods_averaged = options.periods;
  const double time = options.periods * period;
  result.exponents = Exponents(sums, time);
  const std::array<double, 2> early = Exponents(first_half, half * period);
  const StretchSums late_sums{sums.first - first_half.first,
                              sums.determinant - first_half.determinant};
  const std::array<double, 2> late = Exponents(late_sums, (options.periods - half) * period);
  for (int j = 0; j < 2; ++j) result.uncertainty[j] = 0.5 * std::abs(early[j] - late[j]);
  result.contact_fraction = contact_time / time;
  result.multiplicity = internal::DetectMultiplicity(
      history, options.max_multiplicity, x_tolerance, x_tolerance * model.NaturalFrequency(),
      model.NaturalFrequency());
  result.verdict = internal::JudgeAttractor(result.multiplicity, result.exponents[0],
                                            result.uncertainty[0], result.periods_averaged, period);
  return finish(RunOutcome::kCompleted);
}

}  // namespace gearrattle::core
