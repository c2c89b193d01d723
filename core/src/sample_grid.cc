#include "gearrattle/sample_grid.h"

#include <cmath>
#include <limits>

namespace gearrattle::core {

SampleGrid::SampleGrid(double t_end_s, double dt_s) : t_end_s_(t_end_s), dt_s_(dt_s) {
  if (!(dt_s > 0.0 && std::isfinite(dt_s) && t_end_s >= 0.0 && std::isfinite(t_end_s))) return;
  const double ratio = std::floor(t_end_s / dt_s);
  if (!(ratio < 1e15)) {
    size_ = kSaturated;
    return;
  }
  const double slack = kEndSlackUlps * std::numeric_limits<double>::epsilon() * t_end_s;
  auto last = static_cast<std::uint64_t>(ratio);
  // The quotient can be off by one either way; settle on the largest k with
  // k dt <= t_end + slack.
  while (static_cast<double>(last + 1) * dt_s <= t_end_s + slack) ++last;
  while (last > 0 && static_cast<double>(last) * dt_s > t_end_s + slack) --last;
  end_on_grid_ = std::abs(static_cast<double>(last) * dt_s - t_end_s) <= slack;
  size_ = last + 1;
}

double SampleGrid::Time(std::uint64_t k) const {
  if (end_on_grid_ && k + 1 == size_) return t_end_s_;
  const double t = static_cast<double>(k) * dt_s_;
  return t < t_end_s_ ? t : t_end_s_;
}

bool SampleGrid::Contains(double t) const {
  if (empty() || !(t >= 0.0 && t <= t_end_s_)) return false;
  const double nearest = std::round(t / dt_s_);
  for (double k = nearest - 1.0; k <= nearest + 1.0; k += 1.0) {
    if (k >= 0.0 && k < static_cast<double>(size_) &&
        Time(static_cast<std::uint64_t>(k)) == t) {
      return true;
    }
  }
  return false;
}

}  // namespace gearrattle::core
