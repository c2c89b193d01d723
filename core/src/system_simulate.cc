#include "gearrattle/system_simulate.h"

#include <Eigen/Dense>
#include <chrono>

#include "sample_schedule.h"
#include "system_propagator.h"
#include "system_strobe.h"

namespace gearrattle::core {
namespace {

using internal::ElementState;
using internal::RegionKey;

ClearanceContact ContactOf(ElementState state) {
  switch (state) {
    case ElementState::kUpper: return ClearanceContact::kUpper;
    case ElementState::kLower: return ClearanceContact::kLower;
    case ElementState::kFree: break;
  }
  return ClearanceContact::kFree;
}

// Buffers the samples at the schedule's times into blocks and forwards the switches.
class SystemSinkObserver final : public internal::SystemObserver {
 public:
  SystemSinkObserver(const SystemSimulationOptions& options, int coordinates, int clearances,
                     SystemTrajectorySink* sink)
      : report_events_(options.report_events),
        writer_(options.t_end_s, options.sample_dt_s, &options.sample_times_s,
                options.block_size, sink) {
    writer_.block().coordinates = coordinates;
    writer_.block().clearances = clearances;
  }

  double NextSampleTime() const override { return writer_.next(); }

  void OnSample(double t, RegionKey region, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                const Eigen::VectorXd& a) override {
    SystemSampleBlock& block = writer_.block();
    block.t_s.push_back(t);
    block.q.insert(block.q.end(), q.data(), q.data() + q.size());
    block.v.insert(block.v.end(), v.data(), v.data() + v.size());
    block.a.insert(block.a.end(), a.data(), a.data() + a.size());
    for (int e = 0; e < block.clearances; ++e) {
      block.contact.push_back(ContactOf(internal::StateOf(region, e)));
    }
    writer_.Added();
  }

  void OnSwitch(double t, int element, ElementState before, ElementState after,
                double gap_rate) override {
    if (!report_events_) return;
    ClearanceEvent event;
    event.t_s = t;
    event.clearance = element;
    const bool entering = before == ElementState::kFree;
    event.upper = (entering ? after : before) == ElementState::kUpper;
    event.transition = entering ? ContactTransition::kEnter : ContactTransition::kLeave;
    event.gap_rate = gap_rate;
    writer_.Event([&](SystemTrajectorySink* sink) { sink->OnClearanceEvent(event); });
  }

  void Flush() { writer_.Flush(); }
  std::int64_t samples_written() const { return writer_.samples_written(); }
  std::int64_t events_written() const { return writer_.events_written(); }

 private:
  bool report_events_;
  internal::BlockedSampleWriter<SystemSampleBlock, SystemTrajectorySink> writer_;
};

// q'' of a state in its region at time t: M^-1 (f(t) + d_R - K_R q - C_R q').
Eigen::VectorXd AccelerationOf(const internal::SystemDynamics& d, double t,
                               const internal::SystemPhaseState& s) {
  return d.inverse_mass() * (d.Force(t) + d.RegionOffsetForce(s.region) -
                             d.RegionStiffness(s.region) * s.q - d.RegionDamping(s.region) * s.v);
}

}  // namespace

void SystemSampleBlock::clear() {
  t_s.clear();
  q.clear();
  v.clear();
  a.clear();
  contact.clear();
}

void SystemSimulationOptions::CheckInto(ViolationCollector* v, int coordinates) const {
  internal::CheckSystemStart(v, solver, initial_q, initial_v, coordinates);
  internal::CheckSampling(v, t_end_s, sample_dt_s, sample_times_s, block_size);
}

void ValidateSystemSimulation(const SystemModel& system, const SystemSimulationOptions& options) {
  ValidateSystem(system);
  ViolationCollector violations;
  options.CheckInto(&violations, system.size());
  if (violations.empty()) internal::CheckPeriodCount(&violations, options.t_end_s, system.Period());
  violations.ThrowIfAny();
}

std::uint64_t CountSystemSamples(const SystemSimulationOptions& options) {
  return internal::CountSampleTimes(options.t_end_s, options.sample_dt_s, options.sample_times_s);
}

SystemSimulationSummary SimulateSystem(const SystemModel& system,
                                       const SystemSimulationOptions& options,
                                       SystemTrajectorySink* sink,
                                       const CancellationToken* cancel) {
  ValidateSystemSimulation(system, options);
  if (sink == nullptr) throw InvalidInputError({{"sink", "null", "a SystemTrajectorySink", {}}});

  const auto started = std::chrono::steady_clock::now();
  auto propagator = internal::MakeSystemPropagator(system, options.solver);
  const internal::SystemDynamics& dynamics = propagator->dynamics();
  const int n = system.size();
  SystemSinkObserver observer(options, n, static_cast<int>(system.clearances.size()), sink);
  internal::SystemPhaseState phase;
  phase.q = internal::SystemEntries(options.initial_q, n);
  phase.v = internal::SystemEntries(options.initial_v, n);
  phase.region = dynamics.RegionOf(phase.q, phase.v);

  SystemSimulationSummary summary;
  const internal::PeriodWalk walk =
      internal::WalkPeriods(options.t_end_s, system.Period(), [&](std::int64_t p, double tau_end) {
        return propagator->Advance(p, 0.0, tau_end, &phase, &observer, cancel);
      });
  summary.outcome = walk.outcome;
  if (summary.outcome == RunOutcome::kCompleted) {
    // The closing sample at exactly t_end (arcs are half-open), from the equation of motion.
    if (observer.NextSampleTime() <= options.t_end_s) {
      observer.OnSample(observer.NextSampleTime(), phase.region, phase.q, phase.v,
                        AccelerationOf(dynamics, walk.last_tau_s, phase));
    }
  } else if (summary.outcome == RunOutcome::kSolverFailure) {
    summary.message = propagator->failure_message();
  } else {
    summary.message = "cancelled by the caller";
  }
  observer.Flush();

  summary.t_reached_s = walk.t_reached_s;
  summary.final_q.assign(phase.q.data(), phase.q.data() + n);
  summary.final_v.assign(phase.v.data(), phase.v.data() + n);
  summary.samples_written = observer.samples_written();
  summary.events_written = observer.events_written();
  summary.statistics = propagator->statistics();
  summary.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace gearrattle::core
