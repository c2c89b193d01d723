// Runs a sweep as several concurrent Sweep calls (shards) on one channel, so that a
// round_robin channel spreads them over the replicas behind its target. A stream is
// never re-balanced once started; a shard that fails with a transient status
// (UNAVAILABLE: its replica died or drains; RESOURCE_EXHAUSTED: its replica is full;
// ABORTED, CANCELLED by the server; UNKNOWN: a proxy cut the stream of a replica that
// died) is retried, as a new call that the balancer sends to
// a replica that is up, for the points it has not delivered yet (see RemainingShards).
#pragma once

#include <functional>

#include "connection.h"
#include "gearrattle/v1/gearrattle.grpc.pb.h"

namespace gearrattle::cli {

// Called once per point of the original sweep (indices as in the unsharded sweep), in
// any order, never concurrently. What it throws cancels every shard and is rethrown.
using SweepPointSink = std::function<void(const gearrattle::v1::SweepPoint&)>;

// Retries of one shard after the first attempt, with a backoff from 200 ms doubling to 3.2 s:
// enough to ride over a replica restart or a burst of RESOURCE_EXHAUSTED, not so many that a
// sweep against a cluster that is down hangs for minutes.
inline constexpr int kShardRetries = 5;

// The status of the sweep: OK once every point was delivered, else the first
// non-transient failure, or the last failure of a shard that ran out of retries.
grpc::Status RunShardedSweep(gearrattle::v1::GearRattle::Stub& stub, const GlobalOptions& global,
                             const gearrattle::v1::SweepRequest& request, int shards,
                             const SweepPointSink& sink);

}  // namespace gearrattle::cli
