// Internal: what the gear pair's Simulate and the systems' SimulateSystem share: when a
// run is sampled (the fixed-step grid k dt over [0, t_end] merged with listed times, the
// rules those inputs obey, the number of samples they give) and how it walks the
// forcing periods.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "gearrattle/input_error.h"
#include "gearrattle/sample_grid.h"
#include "gearrattle/simulate.h"

namespace gearrattle::core::internal {

// Records every violation, named as SimulateRequest names them: "t_end_s",
// "sample_dt_s", "sample_times_s[3]" (sorted ascending, in [0, t_end]) and
// "chunk_samples" for the block size (in [1, 2^24]).
void CheckSampling(ViolationCollector* violations, double t_end_s, double sample_dt_s,
                   const std::vector<double>& sample_times_s, std::size_t block_size);

// The grid's size plus the listed times on no grid point (repeats once); saturates at
// SampleGrid::kSaturated.
std::uint64_t CountSampleTimes(double t_end_s, double sample_dt_s,
                               const std::vector<double>& sample_times_s);

// The sample times in order, each once: next() is the smallest pending one (+inf when
// none is left), Pop() moves past it.
class SampleSchedule {
 public:
  // `sample_times_s` must outlive the schedule.
  SampleSchedule(double t_end_s, double sample_dt_s, const std::vector<double>* sample_times_s);
  double next() const { return next_; }
  void Pop();

 private:
  const SampleGrid grid_;
  const std::vector<double>* listed_;
  double next_;
  std::uint64_t fixed_index_ = 0;
  std::size_t listed_index_ = 0;
};

// The sampling half of a run's observer, shared by Simulate and SimulateSystem: the
// schedule of sample times, the block filled between flushes and the counts. The observer
// appends a sample to block() and calls Added(); an event is handed over through Event(),
// which flushes first so that the sink sees samples and events in time order.
template <typename Block, typename Sink>
class BlockedSampleWriter {
 public:
  // `sample_times_s` and `sink` must outlive the writer.
  BlockedSampleWriter(double t_end_s, double sample_dt_s,
                      const std::vector<double>* sample_times_s, std::size_t block_size,
                      Sink* sink)
      : schedule_(t_end_s, sample_dt_s, sample_times_s), block_size_(block_size), sink_(sink) {}

  double next() const { return schedule_.next(); }
  Block& block() { return block_; }

  void Added() {
    ++samples_written_;
    if (block_.size() >= block_size_) Flush();
    schedule_.Pop();
  }

  template <typename Forward>
  void Event(Forward forward) {
    Flush();
    forward(sink_);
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
  SampleSchedule schedule_;
  std::size_t block_size_;
  Sink* sink_;
  Block block_;
  std::int64_t samples_written_ = 0;
  std::int64_t events_written_ = 0;
};

// Forcing periods are counted in doubles and int64; 2^53 keeps every count exact.
inline constexpr double kMaxPeriodsPerRun = 9007199254740992.0;

// Records a "t_end_s" violation when the run spans more than kMaxPeriodsPerRun periods.
void CheckPeriodCount(ViolationCollector* violations, double t_end_s, double period_s);

struct PeriodWalk {
  RunOutcome outcome = RunOutcome::kCompleted;
  double t_reached_s = 0.0;  // the end of the last stretch completed
  double last_tau_s = 0.0;   // t_end's time within its period (when completed)
};

// [0, t_end] as whole periods, then the remainder, so that time stays inside one period
// throughout: advance(n, tau_end) runs period n from 0 to tau_end and returns its
// outcome; the walk stops at the first that is not completed.
template <typename Advance>
PeriodWalk WalkPeriods(double t_end_s, double period_s, Advance advance) {
  PeriodWalk walk;
  const auto whole_periods = static_cast<std::int64_t>(std::floor(t_end_s / period_s));
  for (std::int64_t n = 0; n <= whole_periods; ++n) {
    const double tau_end =
        n < whole_periods ? period_s : t_end_s - static_cast<double>(n) * period_s;
    if (!(tau_end > 0.0)) break;
    walk.outcome = advance(n, tau_end);
    if (walk.outcome != RunOutcome::kCompleted) return walk;
    walk.t_reached_s = static_cast<double>(n) * period_s + tau_end;
  }
  walk.t_reached_s = t_end_s;
  walk.last_tau_s = t_end_s - static_cast<double>(whole_periods) * period_s;
  return walk;
}

}  // namespace gearrattle::core::internal
