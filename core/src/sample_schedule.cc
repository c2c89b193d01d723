#include "sample_schedule.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace gearrattle::core::internal {

namespace {
constexpr double kInfinity = std::numeric_limits<double>::infinity();
}  // namespace

void CheckSampling(ViolationCollector* v, double t_end_s, double sample_dt_s,
                   const std::vector<double>& times, std::size_t block_size) {
  v->RequirePositive("t_end_s", t_end_s);
  v->RequireNonNegative("sample_dt_s", sample_dt_s);
  if (block_size < 1 || block_size > (1u << 24)) {
    v->Add("chunk_samples", std::to_string(block_size), "in [1, 16777216]");
  }
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double t = times[i];
    const std::string field = "sample_times_s[" + std::to_string(i) + "]";
    if (!(std::isfinite(t) && t >= 0.0 && t <= t_end_s)) {
      v->Add(field, FormatDouble(t), "in [0, t_end_s]");
      break;
    }
    if (i > 0 && t < times[i - 1]) {
      v->Add(field, FormatDouble(t), "not less than the previous time (sorted ascending)");
      break;
    }
  }
}

std::uint64_t CountSampleTimes(double t_end_s, double sample_dt_s,
                               const std::vector<double>& times) {
  const SampleGrid grid(t_end_s, sample_dt_s);
  if (grid.size() >= SampleGrid::kSaturated) return SampleGrid::kSaturated;
  std::uint64_t listed = 0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (i > 0 && times[i] == times[i - 1]) continue;  // repeats give one sample
    if (!grid.Contains(times[i])) ++listed;
  }
  return grid.size() + listed;
}

SampleSchedule::SampleSchedule(double t_end_s, double sample_dt_s,
                               const std::vector<double>* sample_times_s)
    : grid_(t_end_s, sample_dt_s), listed_(sample_times_s), next_(kInfinity) {
  Pop();
}

void SampleSchedule::Pop() {
  const double fixed = fixed_index_ < grid_.size() ? grid_.Time(fixed_index_) : kInfinity;
  const std::vector<double>& listed = *listed_;
  const double from_list = listed_index_ < listed.size() ? listed[listed_index_] : kInfinity;
  next_ = std::min(fixed, from_list);
  if (next_ == kInfinity) return;
  if (fixed == next_) ++fixed_index_;
  while (listed_index_ < listed.size() && listed[listed_index_] == next_) ++listed_index_;
}

void CheckPeriodCount(ViolationCollector* v, double t_end_s, double period_s) {
  if (!(t_end_s / period_s <= kMaxPeriodsPerRun)) {
    v->Add("t_end_s", FormatDouble(t_end_s),
           "at most 2^53 forcing periods (" + FormatDouble(kMaxPeriodsPerRun * period_s) +
               " s here)");
  }
}

}  // namespace gearrattle::core::internal
