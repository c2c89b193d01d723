#include "gearrattle/simulate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "gearrattle/input_error.h"
#include "propagator.h"
#include "run_up.h"
#include "sample_schedule.h"

namespace gearrattle::core {
namespace {

// Buffers samples at the schedule's times into blocks for the sink and forwards events.
class SinkObserver final : public internal::PropagationObserver {
 public:
  SinkObserver(const SimulationOptions& options, TrajectorySink* sink)
      : report_events_(options.report_events),
        writer_(options.t_end_s, options.sample_dt_s, &options.sample_times_s,
                options.block_size, sink) {
    writer_.block().reserve(options.block_size);
  }

  double NextSampleTime() const override { return writer_.next(); }

  void OnSample(const Sample& sample) override {
    writer_.block().push_back(sample);
    writer_.Added();
  }

  void OnContactEvent(const ContactEvent& event) override {
    if (!report_events_) return;
    writer_.Event([&](TrajectorySink* sink) { sink->OnContactEvent(event); });
  }

  void Flush() { writer_.Flush(); }
  std::int64_t samples_written() const { return writer_.samples_written(); }
  std::int64_t events_written() const { return writer_.events_written(); }

 private:
  bool report_events_;
  internal::BlockedSampleWriter<SampleBlock, TrajectorySink> writer_;
};

}  // namespace

void SimulationOptions::CheckInto(ViolationCollector* v) const {
  const SimulationOptions& o = *this;
  o.solver.CheckInto(v);
  v->RequireFinite("model.initial_state.x_m", o.initial_state.x_m);
  v->RequireFinite("model.initial_state.v_m_s", o.initial_state.v_m_s);
  internal::CheckSampling(v, o.t_end_s, o.sample_dt_s, o.sample_times_s, o.block_size);
  if (o.ramp_to_frequency_hz) {
    v->RequireInRange("ramp_to_frequency_hz", *o.ramp_to_frequency_hz, 1e-6, 1e9, true);
  }
}

void ValidateSimulation(const Model& model, const SimulationOptions& options) {
  ValidateModel(model);
  ViolationCollector violations;
  options.CheckInto(&violations);
  if (options.ramp_to_frequency_hz && model.mesh) {
    violations.Add("ramp_to_frequency_hz", FormatDouble(*options.ramp_to_frequency_hz),
                   "unset with a mesh stiffness wave (a run-up ramps the forcing alone)");
  }
  if (violations.empty()) internal::CheckPeriodCount(&violations, options.t_end_s, model.Period());
  violations.ThrowIfAny();
}

std::uint64_t CountSamples(const SimulationOptions& options) {
  return internal::CountSampleTimes(options.t_end_s, options.sample_dt_s, options.sample_times_s);
}

std::string_view ToString(RunOutcome outcome) {
  switch (outcome) {
    case RunOutcome::kCompleted: return "completed";
    case RunOutcome::kCancelled: return "cancelled";
    case RunOutcome::kSolverFailure: return "solver_failure";
  }
  return "unknown";
}

bool SimulationOptions::IsValid(std::string* error) const {
  ViolationCollector v;
  CheckInto(&v);
  if (!v.empty() && error != nullptr) *error = InvalidInputError(v.violations()).what();
  return v.empty();
}

std::string SimulationSummary::BriefReport() const {
  std::ostringstream out;
  out << "simulation " << ToString(outcome) << " at t = " << t_reached_s << " s: "
      << samples_written << " samples, " << events_written << " events, "
      << statistics.segments << " arcs, " << wall_time_s << " s";
  if (!message.empty()) out << " (" << message << ")";
  return out.str();
}

SimulationSummary Simulate(const Model& model, const SimulationOptions& options,
                           TrajectorySink* sink, const CancellationToken* cancel) {
  ValidateSimulation(model, options);
  if (sink == nullptr) throw InvalidInputError({{"sink", "null", "a TrajectorySink", {}}});

  const auto started = std::chrono::steady_clock::now();
  auto propagator = internal::MakePropagator(model, options.solver);
  SinkObserver observer(options, sink);
  internal::PhaseState phase_state{
      options.initial_state,
      internal::InitialRegion(model, options.initial_state, model.phase_rad)};

  SimulationSummary summary;
  if (options.ramp_to_frequency_hz) {
    const internal::RunUpOutcome run = internal::IntegrateRunUp(model, options, &observer, cancel);
    observer.Flush();
    summary.outcome = run.outcome;
    summary.message = run.outcome == RunOutcome::kCompleted
                          ? "run-up by CVODE (a chirp has no closed form here)"
                          : run.message;
    summary.t_reached_s = run.t_reached_s;
    summary.final_state = run.final_state;
    summary.samples_written = observer.samples_written();
    summary.events_written = observer.events_written();
    summary.statistics = run.statistics;
    summary.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return summary;
  }
  const internal::PeriodWalk walk =
      internal::WalkPeriods(options.t_end_s, model.Period(), [&](std::int64_t n, double tau_end) {
        return propagator->Advance(n, 0.0, tau_end, &phase_state, &observer, cancel);
      });
  summary.outcome = walk.outcome;
  if (summary.outcome == RunOutcome::kCompleted) {
    // The closing sample at exactly t_end (arcs are half-open), from the equation of motion.
    if (observer.NextSampleTime() <= options.t_end_s) {
      observer.OnSample(internal::SampleFromState(model, observer.NextSampleTime(),
                                                  walk.last_tau_s, phase_state));
    }
  } else if (summary.outcome == RunOutcome::kSolverFailure) {
    summary.message = propagator->failure_message();
  } else {
    summary.message = "cancelled by the caller";
  }
  observer.Flush();

  summary.t_reached_s = walk.t_reached_s;
  summary.final_state = phase_state.state;
  summary.samples_written = observer.samples_written();
  summary.events_written = observer.events_written();
  summary.statistics = propagator->statistics();
  summary.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace gearrattle::core
