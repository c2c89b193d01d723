// Time histories: integrate the model from an initial state and stream the motion to a
// sink, at a fixed step and/or at requested times.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "gearrattle/cancellation.h"
#include "gearrattle/input_error.h"
#include "gearrattle/model.h"
#include "gearrattle/solver_options.h"
#include "gearrattle/trajectory.h"

namespace gearrattle::core {

struct SimulationOptions {
  SolverOptions solver;
  State initial_state;          // at t = 0
  double t_end_s = 0.1;         // integrate over [0, t_end]
  double sample_dt_s = 0.0;     // > 0: samples at k * dt, 0 and t_end included (SampleGrid)
  std::vector<double> sample_times_s;  // extra sample times (sorted, in [0, t_end])
  bool report_events = true;    // send contact events to the sink
  std::size_t block_size = 4096;  // samples per SampleBlock handed to the sink
  // A run-up (docs/rattle.md, "Run-ups"): the forcing frequency ramped linearly from the
  // model's to this over [0, t_end], every harmonic with it; integrated by CVODE (with the
  // solver's CVODE settings whatever its kind: the exact engine's closed forms are for one
  // frequency). Not with a mesh stiffness wave.
  std::optional<double> ramp_to_frequency_hz;

  bool IsValid(std::string* error) const;
  // Records every violation of the options alone (field names those of
  // SimulateRequest: "t_end_s", "sample_times_s[3]", "chunk_samples" for block_size,
  // "model.initial_state.*", "model.solver.*").
  void CheckInto(ViolationCollector* violations) const;
};

enum class RunOutcome {
  kCompleted,
  kCancelled,
  kSolverFailure,
};
std::string_view ToString(RunOutcome outcome);

struct SimulationSummary {
  RunOutcome outcome = RunOutcome::kCompleted;
  std::string message;
  double t_reached_s = 0.0;
  State final_state;
  std::int64_t samples_written = 0;
  std::int64_t events_written = 0;
  SolverStatistics statistics;
  double wall_time_s = 0.0;

  std::string BriefReport() const;
};

// Throws InvalidInputError naming every bad field of the model and the options, and a
// run longer than 2^53 forcing periods (beyond that the period count loses integers).
// Simulate() calls it first; services call it to reject a request before queueing it.
void ValidateSimulation(const Model& model, const SimulationOptions& options);

// Number of samples Simulate() delivers for valid options: the SampleGrid of t_end and
// sample_dt plus the listed times that are on no grid point (repeats once); saturates at
// SampleGrid::kSaturated. Services check it against their limits before running.
std::uint64_t CountSamples(const SimulationOptions& options);

// Throws InvalidInputError on invalid model or options. Outcomes (cancelled, solver
// failure) are reported in the summary.
SimulationSummary Simulate(const Model& model, const SimulationOptions& options,
                           TrajectorySink* sink, const CancellationToken* cancel = nullptr);

}  // namespace gearrattle::core
