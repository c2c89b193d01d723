#include "gearrattle/system_lyapunov.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <functional>

#include "attractor_verdict.h"
#include "lyapunov_walk.h"
#include "period_detection.h"
#include "system_orbit_observer.h"
#include "system_propagator.h"
#include "system_strobe.h"

namespace gearrattle::core {

void SystemLyapunovOptions::CheckInto(ViolationCollector* v, int coordinates) const {
  internal::CheckSystemStart(v, solver, initial_q, initial_v, coordinates);
  v->RequireIntInRange("options.transient_periods", transient_periods, 0, 100000000);
  v->RequireIntInRange("options.periods", periods, 2, 100000000);  // two halves
  v->RequireIntInRange("options.max_multiplicity", max_multiplicity, 1, 64);
  v->RequireIntInRange("options.strobe_points", strobe_points, 0, periods);
}

namespace {

// A system's walker for WalkLyapunov (lyapunov_walk.h): a full 2N frame, frame <- Q of
// (J frame) = Q R, sums(i) += ln|R_ii| (+ J's scale on each).
class SystemWalker {
 public:
  using Sums = Eigen::VectorXd;

  SystemWalker(internal::SystemPropagator* propagator, double period,
               internal::SystemPhaseState start, int max_multiplicity, SystemLyapunovResult* result)
      : propagator_(propagator), period_(period),
        d_(2 * static_cast<int>(start.q.size())), phase_(std::move(start)),
        history_size_(2 * static_cast<std::size_t>(max_multiplicity)), result_(result),
        tangent_(d_), frame_(Eigen::MatrixXd::Identity(d_, d_)) {}

  RunOutcome Advance(std::int64_t p, bool tangent, const CancellationToken* cancel) {
    if (tangent) tangent_ = internal::SystemTangentObserver(d_);
    return propagator_->Advance(p, 0.0, period_, &phase_, tangent ? &tangent_ : nullptr, cancel);
  }
  void Stretch(Eigen::VectorXd* sums) {
    const internal::ScaledMatrix& jacobian = tangent_.map();
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(jacobian.m * frame_);
    const Eigen::MatrixXd& packed = qr.matrixQR();
    frame_ = qr.householderQ() * Eigen::MatrixXd::Identity(d_, d_);
    for (Eigen::Index i = 0; i < d_; ++i) {
      (*sums)(i) += std::log(std::abs(packed(i, i))) + jacobian.log_scale;
    }
  }
  void Remember(bool strobe) {
    Eigen::VectorXd state(d_);
    state << phase_.q, phase_.v;
    if (strobe) result_->strobe_states.emplace_back(state.data(), state.data() + d_);
    history_.push_back(std::move(state));
    if (history_.size() > history_size_) history_.pop_front();
  }

  const internal::SystemPhaseState& phase() const { return phase_; }
  const std::deque<Eigen::VectorXd>& history() const { return history_; }

 private:
  internal::SystemPropagator* propagator_;
  const double period_;
  const int d_;
  internal::SystemPhaseState phase_;
  const std::size_t history_size_;
  SystemLyapunovResult* result_;
  internal::SystemTangentObserver tangent_;
  Eigen::MatrixXd frame_;
  std::deque<Eigen::VectorXd> history_;
};

}  // namespace

SystemLyapunovResult ComputeSystemLyapunov(const SystemModel& system,
                                           const SystemLyapunovOptions& options,
                                           const CancellationToken* cancel) {
  internal::ValidateSystemRun(system, options);

  const auto started = std::chrono::steady_clock::now();
  SystemLyapunovResult result;
  auto propagator = internal::MakeSystemPropagator(system, options.solver);
  const internal::SystemDynamics& dynamics = propagator->dynamics();
  const int n = system.size();
  const int d = 2 * n;
  const double period = system.Period();
  internal::SystemPhaseState start;
  start.q = internal::SystemEntries(options.initial_q, n);
  start.v = internal::SystemEntries(options.initial_v, n);
  start.region = dynamics.RegionOf(start.q, start.v);
  SystemWalker walker(propagator.get(), period, std::move(start), options.max_multiplicity,
                      &result);
  auto finish = [&](RunOutcome outcome) {
    result.outcome = outcome;
    if (outcome == RunOutcome::kCancelled) result.message = "cancelled by the caller";
    if (outcome == RunOutcome::kSolverFailure) result.message = propagator->failure_message();
    const internal::SystemPhaseState& phase = walker.phase();
    result.final_state.assign(phase.q.data(), phase.q.data() + n);
    result.final_state.insert(result.final_state.end(), phase.v.data(), phase.v.data() + n);
    result.statistics = propagator->statistics();
    result.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return result;
  };

  Eigen::VectorXd sums = Eigen::VectorXd::Zero(d), first_half = sums;
  const RunOutcome outcome = internal::WalkLyapunov(
      &walker, {options.transient_periods, options.periods, options.strobe_points}, &sums,
      &first_half, cancel);
  if (outcome != RunOutcome::kCompleted) return finish(outcome);

  result.periods_averaged = options.periods;
  Eigen::VectorXd exponents, uncertainty;
  internal::SpreadExponents(
      sums, first_half, options.periods, period,
      [](const Eigen::VectorXd& s, double time) { return Eigen::VectorXd(s / time); }, &exponents,
      &uncertainty);
  // QR orders the stretchings only asymptotically; the exponents are reported sorted,
  // each with its own uncertainty.
  std::vector<int> order(static_cast<std::size_t>(d));
  for (int i = 0; i < d; ++i) order[static_cast<std::size_t>(i)] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return exponents(a) > exponents(b); });
  for (const int i : order) {
    result.exponents.push_back(exponents(i));
    result.uncertainty.push_back(uncertainty(i));
  }
  const internal::StrobeTest<Eigen::VectorXd> test = internal::SystemStrobeTest(
      internal::SystemStrobeTolerance(system, options.solver, 0.0),
      internal::FastestNaturalRate(dynamics), n);
  const std::deque<Eigen::VectorXd>& history = walker.history();
  const int k = internal::DetectPeriod(history, options.max_multiplicity, test);
  result.multiplicity = k > 0 ? internal::TruePeriod(history, k, test) : 0;
  result.verdict = internal::JudgeAttractor(result.multiplicity, result.exponents[0],
                                            result.uncertainty[0], result.periods_averaged,
                                            period);
  return finish(RunOutcome::kCompleted);
}

}  // namespace gearrattle::core
