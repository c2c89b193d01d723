// Splitting one Sweep into independent shards. A shard is the same SweepRequest with a
// selection of the grid's points (SweepRequest.points): the server computes those points
// only and reports them under their indices in the whole grid, with the inputs, start
// states, cache keys (hence cache entries) of the unsharded sweep. Shards must keep
// every continuation line whole:
//  - without continuation every point is independent: contiguous blocks of indices;
//  - with continuation blocks of whole inner lines (each starts from
//    model.initial_state); a 1-D continuation sweep is a single line: one shard.
#pragma once

#include <cstdint>
#include <unordered_set>
#include <vector>

#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::cli {

// Points on an axis: its listed values or its range's steps.
std::uint64_t AxisSize(const gearrattle::v1::SweepAxis& axis);
bool HasOuterAxis(const gearrattle::v1::SweepRequest& request);
// The grid's points: inner times outer.
std::uint64_t GridSize(const gearrattle::v1::SweepRequest& request);

// At most `shards` requests (fewer when there are fewer points or lines) covering every
// point of `request` once.
std::vector<gearrattle::v1::SweepRequest> SplitSweep(const gearrattle::v1::SweepRequest& request,
                                                     int shards);

// The points of `shard` whose index is not in `delivered`, as one request (nullopt-like:
// no ranges when nothing is left): under continuation the incomplete lines, whole.
gearrattle::v1::SweepRequest RemainingShard(const gearrattle::v1::SweepRequest& shard,
                                            const std::unordered_set<std::uint64_t>& delivered);

// Points a shard selects.
std::uint64_t SelectedPoints(const gearrattle::v1::SweepRequest& shard);

}  // namespace gearrattle::cli
