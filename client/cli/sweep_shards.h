// Splitting one Sweep into independent shards, and mapping the shards' points back.
//
// A shard is a SweepRequest of its own over a subset of the grid: the same model,
// options and continuation, with some of the inner and/or outer axis values. Its points
// are exactly the original sweep's points: a point's inputs are the base model with its
// inner and outer values applied, and its start state is model.initial_state (no
// continuation) or the steady state of its predecessor on the same inner line
// (continuation). So shards must keep every continuation line whole:
//  - without continuation every point is independent, and any subset of either axis is
//    a valid shard (the longer axis is split into contiguous blocks);
//  - with continuation only the outer axis is split (each line starts from
//    model.initial_state); a 1-D continuation sweep is a single line: one shard.
// The cache keys, hence the cache entries, are the same as the unsharded sweep's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <unordered_set>
#include <vector>

#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::cli {

struct SweepShard {
  gearrattle::v1::SweepRequest request;
  std::vector<std::size_t> inner;  // original inner index of each request.inner value
  std::vector<std::size_t> outer;  // original outer index of each outer value ({0} for 1-D)
};

// At most `shards` shards (fewer when an axis is shorter, one for a 1-D continuation
// sweep) covering every point of `request` once.
std::vector<SweepShard> SplitSweep(const gearrattle::v1::SweepRequest& request, int shards);

// The points of `shard` whose original index is not in `delivered`, as shards again:
// under continuation the incomplete lines, whole; otherwise the missing points, one
// shard per distinct set of missing inner indices (a single shard for a 1-D sweep).
std::vector<SweepShard> RemainingShards(const gearrattle::v1::SweepRequest& request,
                                        const SweepShard& shard,
                                        const std::unordered_set<std::uint64_t>& delivered);

// `shard` plus one point known to resolve (at original indices inner, outer), so that
// the server, which rejects a call none of whose points resolve, reports each of the
// shard's invalid points instead, as it does in the unsharded sweep. The extra point
// comes with the inner value of `inner` across the shard's outer values, or with the
// outer line of `outer` when the shard holds whole inner lines; those points belong to
// the sweep anyway (the caller drops the copies). nullopt when no such shard exists (a
// 1-D sweep with continuation: one line, nothing may be added to it).
std::optional<SweepShard> WithValidPoint(const gearrattle::v1::SweepRequest& request,
                                         const SweepShard& shard, std::size_t inner,
                                         std::size_t outer);

// Rewrites a point of `shard` as the original sweep reports it: index, inner_index,
// outer_index and total, and the axis positions named in its error ("inner.values[3]").
void ToOriginalPoint(const gearrattle::v1::SweepRequest& request, const SweepShard& shard,
                     gearrattle::v1::SweepPoint* point);

}  // namespace gearrattle::cli
