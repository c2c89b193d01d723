// The plan of a coupled system's sweep, as SweepPlan is the gear pair's: its grid of one
// or two axes (each a SystemParameter: the frequency, the excitation scale, a path, or a
// coordinate's start), the points a caller selected, the units of work (the same layout,
// LayOutSweepWork), the continuation order they are walked in (WalkSweepItem) and every
// point's inputs. The service's Sweep runs it on its worker pool like the gear pair's.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "gearrattle/driveline_parameter.h"
#include "gearrattle/sweep_plan.h"
#include "gearrattle/system.h"
#include "gearrattle/system_continuation.h"
#include "gearrattle/system_steady_state.h"

namespace gearrattle::core {

// Where a system's point starts: q and q' (empty: zeros).
struct SystemStart {
  std::vector<double> q, v;
};

// A driveline's sweep: its axes are paths in the driveline, and each point's system is
// the driveline at the point's values, resolved where the point is solved (a value the
// resolution rejects is that point's alone). SystemSweepSpec's system, inner and outer
// are then not used.
struct DrivelineSweepAxes {
  DrivelineModel driveline;
  DrivelineParameter inner;
  std::optional<DrivelineParameter> outer;
};

struct SystemSweepSpec {
  std::optional<DrivelineSweepAxes> driveline;
  SystemModel system;
  SystemSteadyOptions steady;  // its initial_q / initial_v: the base start
  SystemParameter inner;
  std::vector<double> inner_values;  // varies fastest
  std::optional<SystemParameter> outer;
  std::vector<double> outer_values;  // empty without an outer axis
  ContinuationDirection continuation = ContinuationDirection::kNone;
  std::vector<IndexRange> points;  // as SweepSpec's; empty: all
};

struct SystemSweepPointInputs : SweepPointPlace {
  bool two_dimensional = false;
  SystemModel system;          // at both axes' values (validity is the point's to check)
  std::optional<DrivelineModel> driveline;  // a driveline's sweep: at both values (system empty)
  SystemSteadyOptions steady;  // initial_q / initial_v: where this point starts
};

class SystemSweepPlan {
 public:
  using Start = SystemStart;
  using WorkItem = BasicSweepWorkItem<SystemStart>;
  using PointInputs = SystemSweepPointInputs;
  // Solves one point; returns the start of the next point of its line under continuation
  // (the point's strobe state), or nullopt (the next starts from the line's start).
  using PointSolver = std::function<std::optional<SystemStart>(const SystemSweepPointInputs&)>;
  using Proceed = std::function<bool()>;

  // Checks the point ranges ("points[i]", CheckPointRanges) and lays out the work; the
  // system, the axes and the options are the caller's to have checked.
  explicit SystemSweepPlan(SystemSweepSpec spec);

  const SystemSweepSpec& spec() const { return spec_; }
  std::size_t inner_count() const { return spec_.inner_values.size(); }
  std::uint64_t selected_size() const { return selected_size_; }
  const std::vector<WorkItem>& work() const { return work_; }

  // Point (outer, inner), starting from `start`.
  SystemSweepPointInputs Point(std::size_t outer_index, std::size_t inner_index,
                               const SystemStart& start) const;
  // As SweepPlan::Walk.
  std::optional<WorkItem> Walk(const WorkItem& item, const PointSolver& solve,
                               const Proceed& proceed) const;

 private:
  // The base start, with the outer axis's entry when that is a start.
  SystemStart LineStart(std::size_t outer_index) const;

  SystemSweepSpec spec_;
  std::vector<WorkItem> work_;
  std::uint64_t selected_size_ = 0;
};

}  // namespace gearrattle::core
