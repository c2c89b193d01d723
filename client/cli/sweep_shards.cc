#include "sweep_shards.h"

#include <algorithm>

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

bool Continued(const v1::SweepRequest& request) {
  return request.continuation() != v1::CONTINUATION_NONE;
}

// The unit a shard is cut in: a point, or under continuation an inner line.
std::uint64_t Unit(const v1::SweepRequest& request) {
  return Continued(request) ? AxisSize(request.inner()) : 1;
}

v1::SweepRequest WithRanges(const v1::SweepRequest& request,
                            const std::vector<std::pair<std::uint64_t, std::uint64_t>>& ranges) {
  v1::SweepRequest shard = request;
  shard.clear_points();
  for (const auto& [begin, end] : ranges) {
    v1::IndexRange* range = shard.add_points();
    range->set_begin(begin);
    range->set_end(end);
  }
  return shard;
}

// The shard's ranges, or the whole grid when it has none.
std::vector<std::pair<std::uint64_t, std::uint64_t>> Ranges(const v1::SweepRequest& shard) {
  std::vector<std::pair<std::uint64_t, std::uint64_t>> ranges;
  for (const v1::IndexRange& r : shard.points()) ranges.emplace_back(r.begin(), r.end());
  if (ranges.empty()) ranges.emplace_back(0, GridSize(shard));
  return ranges;
}

}  // namespace

std::uint64_t AxisSize(const v1::SweepAxis& axis) {
  return axis.has_range() ? axis.range().steps() : static_cast<std::uint64_t>(axis.values_size());
}

bool HasOuterAxis(const v1::SweepRequest& request) {
  const v1::SweepAxis& outer = request.outer();
  return outer.parameter() != v1::SWEEP_PARAMETER_UNSPECIFIED || !outer.values().empty() ||
         outer.has_range() || !outer.system_parameter().empty();
}

std::uint64_t GridSize(const v1::SweepRequest& request) {
  return AxisSize(request.inner()) * (HasOuterAxis(request) ? AxisSize(request.outer()) : 1);
}

std::vector<v1::SweepRequest> SplitSweep(const v1::SweepRequest& request, int shards) {
  const std::uint64_t unit = std::max<std::uint64_t>(Unit(request), 1);
  const std::uint64_t units = GridSize(request) / unit;
  const std::uint64_t pieces =
      std::clamp<std::uint64_t>(static_cast<std::uint64_t>(std::max(shards, 1)), 1,
                                std::max<std::uint64_t>(units, 1));
  std::vector<v1::SweepRequest> result;
  for (std::uint64_t k = 0; k < pieces; ++k) {
    // Contiguous blocks whose sizes differ by one unit at most.
    const std::uint64_t begin = k * units / pieces;
    const std::uint64_t end = (k + 1) * units / pieces;
    result.push_back(pieces == 1 ? request : WithRanges(request, {{begin * unit, end * unit}}));
  }
  return result;
}

v1::SweepRequest RemainingShard(const v1::SweepRequest& shard,
                                const std::unordered_set<std::uint64_t>& delivered) {
  const std::uint64_t unit = std::max<std::uint64_t>(Unit(shard), 1);
  std::vector<std::pair<std::uint64_t, std::uint64_t>> missing;
  for (const auto& [begin, end] : Ranges(shard)) {
    for (std::uint64_t first = begin; first < end; first += unit) {
      bool complete = true;
      for (std::uint64_t i = first; i < first + unit && complete; ++i) {
        complete = delivered.contains(i);
      }
      if (complete) continue;
      if (!missing.empty() && missing.back().second == first) {
        missing.back().second = first + unit;  // extend the previous range
      } else {
        missing.emplace_back(first, first + unit);
      }
    }
  }
  return WithRanges(shard, missing);
}

std::uint64_t SelectedPoints(const v1::SweepRequest& shard) {
  std::uint64_t points = 0;
  for (const auto& [begin, end] : Ranges(shard)) points += end - begin;
  return points;
}

}  // namespace gearrattle::cli
