// Time histories of a coupled system (gearrattle/system.h): integrate from an initial
// state and stream q, q', q'' and each clearance's contact state to a sink at a fixed
// step and/or at listed times, with the clearances' switches as events. The gear pair's
// Simulate (gearrattle/simulate.h) for N coordinates; the same sampling rules.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "gearrattle/cancellation.h"
#include "gearrattle/input_error.h"
#include "gearrattle/simulate.h"
#include "gearrattle/solver_options.h"
#include "gearrattle/system.h"

namespace gearrattle::core {

struct SystemSimulationOptions {
  SolverOptions solver;
  std::vector<double> initial_q;  // N entries at t = 0 (empty: zero)
  std::vector<double> initial_v;  // N entries (empty: zero)
  double t_end_s = 0.0;           // integrate over [0, t_end], in the system's time unit
  double sample_dt_s = 0.0;       // > 0: samples at k dt, 0 and t_end included (SampleGrid)
  std::vector<double> sample_times_s;  // extra sample times (sorted, in [0, t_end])
  bool report_events = true;      // send the clearances' switches to the sink
  std::size_t block_size = 4096;  // samples per block handed to the sink

  // Records every violation, named as SimulateRequest names them ("t_end_s",
  // "system.initial_state.q[1]", "system.solver.*", "chunk_samples" for block_size).
  void CheckInto(ViolationCollector* violations, int coordinates) const;
};

// A clearance's contact state in a sample: beyond its upper stop, between, below its
// lower stop.
enum class ClearanceContact : std::int8_t { kLower = -1, kFree = 0, kUpper = 1 };

// Columnar samples of N coordinates and E clearances: sample i's coordinate j at
// q[i * N + j] (v, a likewise), its clearance e's state at contact[i * E + e].
struct SystemSampleBlock {
  int coordinates = 0;
  int clearances = 0;
  std::vector<double> t_s, q, v, a;
  std::vector<ClearanceContact> contact;

  std::size_t size() const { return t_s.size(); }
  bool empty() const { return t_s.empty(); }
  void clear();
};

// A clearance's gap reaches one of its stops: contact begins (enter) or ends (leave).
struct ClearanceEvent {
  double t_s = 0.0;
  int clearance = 0;  // index into SystemModel::clearances
  bool upper = true;  // which stop
  ContactTransition transition = ContactTransition::kEnter;
  double gap_rate = 0.0;  // w . q' at the switch (the impact velocity on entry)
};

// Receives a run's output in time order from the solving thread; it may block.
class SystemTrajectorySink {
 public:
  virtual ~SystemTrajectorySink() = default;
  virtual void OnSamples(const SystemSampleBlock& block) = 0;
  virtual void OnClearanceEvent(const ClearanceEvent& event) = 0;
};

struct SystemSimulationSummary {
  RunOutcome outcome = RunOutcome::kCompleted;
  std::string message;
  double t_reached_s = 0.0;
  std::vector<double> final_q, final_v;
  std::int64_t samples_written = 0;
  std::int64_t events_written = 0;
  SolverStatistics statistics;
  double wall_time_s = 0.0;
};

// Throws InvalidInputError naming every bad field of the system and the options, and a
// run longer than 2^53 forcing periods.
void ValidateSystemSimulation(const SystemModel& system, const SystemSimulationOptions& options);

// What SimulateSystem delivers for valid options (as CountSamples of the gear pair's).
std::uint64_t CountSystemSamples(const SystemSimulationOptions& options);

// Throws InvalidInputError for an invalid system, options or a null sink; outcomes
// (cancelled, solver failure) are reported in the summary.
SystemSimulationSummary SimulateSystem(const SystemModel& system,
                                       const SystemSimulationOptions& options,
                                       SystemTrajectorySink* sink,
                                       const CancellationToken* cancel = nullptr);

}  // namespace gearrattle::core
