#include "gearrattle/simulate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "gearrattle/input_error.h"
#include "gearrattle/sample_grid.h"
#include "propagator.h"

namespace gearrattle::core {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Merges the fixed-step grid k dt with the requested times, buffers samples into
// blocks for the sink and forwards events.
class SinkObserver final : public internal::PropagationObserver {
 public:
  SinkObserver(const SimulationOptions& options, TrajectorySink* sink)
      : options_(options), grid_(options.t_end_s, options.sample_dt_s), sink_(sink) {
    block_.reserve(options.block_size);
    Advance();
  }

  double NextSampleTime() const override { return next_; }

  void OnSample(const Sample& sample) override {
    block_.push_back(sample);
    ++samples_written_;
    if (block_.size() >= options_.block_size) Flush();
    Advance();
  }

  void OnContactEvent(const ContactEvent& event) override {
    if (!options_.report_events) return;
    Flush();  // keep samples and events in time order for the sink
    sink_->OnContactEvent(event);
    ++events_written_;
  }

  void Flush() {
    if (block_.empty()) return;
    sink_->OnSamples(block_);
    block_.clear();
  }

  std::int64_t samples_written() const { return samples_written_; }
  std::int64_t events_written() const { return events_written_; }

 private:
  // Moves next_ to the smallest pending time of either source (equal times once).
  void Advance() {
    const double fixed = fixed_index_ < grid_.size() ? grid_.Time(fixed_index_) : kInfinity;
    const double listed = listed_index_ < options_.sample_times_s.size()
                              ? options_.sample_times_s[listed_index_]
                              : kInfinity;
    next_ = std::min(fixed, listed);
    if (next_ == kInfinity) return;
    if (fixed == next_) ++fixed_index_;
    while (listed_index_ < options_.sample_times_s.size() &&
           options_.sample_times_s[listed_index_] == next_) {
      ++listed_index_;
    }
  }

  const SimulationOptions& options_;
  const SampleGrid grid_;
  TrajectorySink* sink_;
  SampleBlock block_;
  double next_ = kInfinity;
  std::uint64_t fixed_index_ = 0;
  std::size_t listed_index_ = 0;
  std::int64_t samples_written_ = 0;
  std::int64_t events_written_ = 0;
};

}  // namespace

void SimulationOptions::CheckInto(ViolationCollector* v) const {
  const SimulationOptions& o = *this;
  o.solver.CheckInto(v);
  v->RequireFinite("model.initial_state.x_m", o.initial_state.x_m);
  v->RequireFinite("model.initial_state.v_m_s", o.initial_state.v_m_s);
  v->RequirePositive("t_end_s", o.t_end_s);
  v->RequireNonNegative("sample_dt_s", o.sample_dt_s);
  if (o.block_size < 1 || o.block_size > (1u << 24)) {
    v->Add("chunk_samples", std::to_string(o.block_size), "in [1, 16777216]");
  }
  for (std::size_t i = 0; i < o.sample_times_s.size(); ++i) {
    const double t = o.sample_times_s[i];
    const std::string field = "sample_times_s[" + std::to_string(i) + "]";
    if (!(std::isfinite(t) && t >= 0.0 && t <= o.t_end_s)) {
      v->Add(field, FormatDouble(t), "in [0, t_end_s]");
      break;
    }
    if (i > 0 && t < o.sample_times_s[i - 1]) {
      v->Add(field, FormatDouble(t), "not less than the previous time (sorted ascending)");
      break;
    }
  }
}

namespace {
// Periods are counted in doubles and int64; 2^53 keeps every count exact.
constexpr double kMaxPeriodsPerRun = 9007199254740992.0;
}  // namespace

void ValidateSimulation(const Model& model, const SimulationOptions& options) {
  ValidateModel(model);
  ViolationCollector violations;
  options.CheckInto(&violations);
  if (violations.empty() && !(options.t_end_s / model.Period() <= kMaxPeriodsPerRun)) {
    violations.Add("t_end_s", FormatDouble(options.t_end_s),
                   "at most 2^53 forcing periods (" +
                       FormatDouble(kMaxPeriodsPerRun * model.Period()) + " s here)");
  }
  violations.ThrowIfAny();
}

std::uint64_t CountSamples(const SimulationOptions& options) {
  const SampleGrid grid(options.t_end_s, options.sample_dt_s);
  if (grid.size() >= SampleGrid::kSaturated) return SampleGrid::kSaturated;
  std::uint64_t listed = 0;
  const std::vector<double>& times = options.sample_times_s;
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (i > 0 && times[i] == times[i - 1]) continue;  // repeats give one sample
    if (!grid.Contains(times[i])) ++listed;
  }
  return grid.size() + listed;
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
  const double period = model.Period();
  // Whole periods, then the remainder; time stays inside the period throughout.
  const auto whole_periods = static_cast<std::int64_t>(std::floor(options.t_end_s / period));
  double t_reached = 0.0;
  for (std::int64_t n = 0; n <= whole_periods && summary.outcome == RunOutcome::kCompleted;
       ++n) {
    const double tau_end =
        n < whole_periods ? period : options.t_end_s - static_cast<double>(n) * period;
    if (!(tau_end > 0.0)) break;
    summary.outcome = propagator->Advance(n, 0.0, tau_end, &phase_state, &observer, cancel);
    if (summary.outcome == RunOutcome::kCompleted) {
      t_reached = static_cast<double>(n) * period + tau_end;
    }
  }
  if (summary.outcome == RunOutcome::kCompleted) {
    t_reached = options.t_end_s;
    // The closing sample at exactly t_end (arcs are half-open), from the equation of motion.
    if (observer.NextSampleTime() <= options.t_end_s) {
      const double tau = options.t_end_s - static_cast<double>(whole_periods) * period;
      observer.OnSample(internal::SampleFromState(model, observer.NextSampleTime(), tau,
                                                  phase_state));
    }
  } else if (summary.outcome == RunOutcome::kSolverFailure) {
    summary.message = propagator->failure_message();
  } else {
    summary.message = "cancelled by the caller";
  }
  observer.Flush();

  summary.t_reached_s = t_reached;
  summary.final_state = phase_state.state;
  summary.samples_written = observer.samples_written();
  summary.events_written = observer.events_written();
  summary.statistics = propagator->statistics();
  summary.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace gearrattle::core
