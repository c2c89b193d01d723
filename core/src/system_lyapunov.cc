#include "gearrattle/system_lyapunov.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <functional>

#include "attractor_verdict.h"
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

// frame <- Q of (J frame) = Q R; sums += ln|R_ii| (+ J's scale on each).
void Stretch(const internal::ScaledMatrix& jacobian, Eigen::MatrixXd* frame,
             Eigen::VectorXd* sums) {
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(jacobian.m * *frame);
  const Eigen::MatrixXd& packed = qr.matrixQR();
  const Eigen::Index d = packed.rows();
  *frame = qr.householderQ() * Eigen::MatrixXd::Identity(d, d);
  for (Eigen::Index i = 0; i < d; ++i) {
    (*sums)(i) += std::log(std::abs(packed(i, i))) + jacobian.log_scale;
  }
}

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
  internal::SystemPhaseState phase;
  phase.q = internal::SystemEntries(options.initial_q, n);
  phase.v = internal::SystemEntries(options.initial_v, n);
  phase.region = dynamics.RegionOf(phase.q, phase.v);
  auto finish = [&](RunOutcome outcome) {
    result.outcome = outcome;
    if (outcome == RunOutcome::kCancelled) result.message = "cancelled by the caller";
    if (outcome == RunOutcome::kSolverFailure) result.message = propagator->failure_message();
    result.final_state.assign(phase.q.data(), phase.q.data() + n);
    result.final_state.insert(result.final_state.end(), phase.v.data(), phase.v.data() + n);
    result.statistics = propagator->statistics();
    result.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return result;
  };

  std::int64_t p = 0;
  for (; p < options.transient_periods; ++p) {
    const RunOutcome outcome = propagator->Advance(p, 0.0, period, &phase, nullptr, cancel);
    if (outcome != RunOutcome::kCompleted) return finish(outcome);
  }

  const internal::StrobeTest<Eigen::VectorXd> test = internal::SystemStrobeTest(
      internal::SystemStrobeTolerance(system, options.solver, 0.0),
      internal::FastestNaturalRate(dynamics), n);
  const std::size_t history_size = 2 * static_cast<std::size_t>(options.max_multiplicity);
  std::deque<Eigen::VectorXd> history;
  Eigen::MatrixXd frame = Eigen::MatrixXd::Identity(d, d);
  Eigen::VectorXd sums = Eigen::VectorXd::Zero(d), first_half = sums;
  const int half = options.periods / 2;
  for (int i = 0; i < options.periods; ++i, ++p) {
    internal::SystemTangentObserver tangent(d);
    const RunOutcome outcome = propagator->Advance(p, 0.0, period, &phase, &tangent, cancel);
    if (outcome != RunOutcome::kCompleted) return finish(outcome);
    Stretch(tangent.map(), &frame, &sums);
    if (i + 1 == half) first_half = sums;
    Eigen::VectorXd strobe(d);
    strobe << phase.q, phase.v;
    if (options.periods - i <= options.strobe_points) {
      result.strobe_states.emplace_back(strobe.data(), strobe.data() + d);
    }
    history.push_back(std::move(strobe));
    if (history.size() > history_size) history.pop_front();
  }

  result.periods_averaged = options.periods;
  const Eigen::VectorXd exponents = sums / (options.periods * period);
  const Eigen::VectorXd early = first_half / (half * period);
  const Eigen::VectorXd late = (sums - first_half) / ((options.periods - half) * period);
  // QR orders the stretchings only asymptotically; the exponents are reported sorted,
  // each with its own uncertainty.
  std::vector<int> order(static_cast<std::size_t>(d));
  for (int i = 0; i < d; ++i) order[static_cast<std::size_t>(i)] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return exponents(a) > exponents(b); });
  for (const int i : order) {
    result.exponents.push_back(exponents(i));
    result.uncertainty.push_back(0.5 * std::abs(early(i) - late(i)));
  }
  const int k = internal::DetectPeriod(history, options.max_multiplicity, test);
  result.multiplicity = k > 0 ? internal::TruePeriod(history, k, test) : 0;
  result.verdict = internal::JudgeAttractor(result.multiplicity, result.exponents[0],
                                            result.uncertainty[0], result.periods_averaged,
                                            period);
  return finish(RunOutcome::kCompleted);
}

}  // namespace gearrattle::core
