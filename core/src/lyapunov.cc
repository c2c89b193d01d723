#include "gearrattle/lyapunov.h"

#include <chrono>
#include <cmath>
#include <deque>

#include "attractor_verdict.h"
#include "gearrattle/steady_state.h"
#include "lyapunov_walk.h"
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
  StretchSums operator-(const StretchSums& other) const {
    return {first - other.first, determinant - other.determinant};
  }
};

std::array<double, 2> Exponents(const StretchSums& sums, double time) {
  return {sums.first / time, (sums.determinant - sums.first) / time};
}

// The gear pair's walker for WalkLyapunov (lyapunov_walk.h). Its frame is one unit vector
// q: applying a period's Jacobian J = e^L m to it and re-normalising is the QR of a 2x2
// frame, q's stretching is r11, and r22 = |det J| / r11 follows from the determinant,
// which the arcs give to full relative precision even when J is far from orthogonal.
class GearPairWalker {
 public:
  using Sums = StretchSums;

  GearPairWalker(const Model& model, internal::Propagator* propagator, const State& start,
                 int max_multiplicity, LyapunovResult* result)
      : propagator_(propagator), period_(model.Period()),
        phase_state_{start, internal::InitialRegion(model, start, model.phase_rad)},
        history_size_(2 * static_cast<std::size_t>(max_multiplicity)), result_(result) {}

  RunOutcome Advance(std::int64_t n, bool tangent, const CancellationToken* cancel) {
    if (tangent) tangent_ = PeriodTangent{};
    return propagator_->Advance(n, 0.0, period_, &phase_state_, tangent ? &tangent_ : nullptr,
                                cancel);
  }
  void Stretch(StretchSums* sums) {
    const internal::ScaledMatrix2& jacobian = tangent_.monodromy();
    const internal::Matrix2& m = jacobian.m;
    const double b0 = m.a11 * q_[0] + m.a12 * q_[1];
    const double b1 = m.a21 * q_[0] + m.a22 * q_[1];
    const double r11 = std::hypot(b0, b1);
    q_[0] = b0 / r11;
    q_[1] = b1 / r11;
    sums->first += std::log(r11) + jacobian.log_scale;
    sums->determinant += jacobian.LogDeterminant();
    contact_time_ += tangent_.contact_time();
  }
  void Remember(bool strobe) {
    history_.push_back(phase_state_.state);
    if (history_.size() > history_size_) history_.pop_front();
    if (strobe) result_->strobe_points.push_back(phase_state_.state);
  }

  const State& state() const { return phase_state_.state; }
  const std::deque<State>& history() const { return history_; }
  double contact_time() const { return contact_time_; }

 private:
  internal::Propagator* propagator_;
  const double period_;
  internal::PhaseState phase_state_;
  const std::size_t history_size_;
  LyapunovResult* result_;
  PeriodTangent tangent_;
  double q_[2] = {1.0, 0.0};
  double contact_time_ = 0.0;
  std::deque<State> history_;
};

}  // namespace

LyapunovResult ComputeLyapunov(const Model& model, const LyapunovOptions& options,
                               const CancellationToken* cancel) {
  internal::ValidateRun(model, options);

  const auto started = std::chrono::steady_clock::now();
  LyapunovResult result;
  auto propagator = internal::MakePropagator(model, options.solver);
  const double period = model.Period();
  GearPairWalker walker(model, propagator.get(), options.initial_state, options.max_multiplicity,
                        &result);
  auto finish = [&](RunOutcome outcome) {
    result.outcome = outcome;
    if (outcome == RunOutcome::kCancelled) result.message = "cancelled by the caller";
    if (outcome == RunOutcome::kSolverFailure) result.message = propagator->failure_message();
    result.final_state = walker.state();
    result.statistics = propagator->statistics();
    result.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return result;
  };

  StretchSums sums, first_half;
  const RunOutcome outcome = internal::WalkLyapunov(
      &walker, {options.transient_periods, options.periods, options.strobe_points}, &sums,
      &first_half, cancel);
  if (outcome != RunOutcome::kCompleted) return finish(outcome);

  result.periods_averaged = options.periods;
  internal::SpreadExponents(sums, first_half, options.periods, period, Exponents,
                            &result.exponents, &result.uncertainty);
  result.contact_fraction = walker.contact_time() / (options.periods * period);
  SteadyStateOptions tolerance_of;  // the repetition test of a converged steady state
  tolerance_of.solver = options.solver;
  const double x_tolerance = tolerance_of.EffectiveTolerance();
  result.multiplicity = internal::DetectMultiplicity(
      walker.history(), options.max_multiplicity, x_tolerance,
      x_tolerance * model.NaturalFrequency(), model.NaturalFrequency());
  result.verdict = internal::JudgeAttractor(result.multiplicity, result.exponents[0],
                                            result.uncertainty[0], result.periods_averaged, period);
  return finish(RunOutcome::kCompleted);
}

}  // namespace gearrattle::core
