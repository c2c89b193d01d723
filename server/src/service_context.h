// What every call needs from the service: configuration, the worker pool, the cache and
// the tracker of calls in flight and the metrics they count in. Owned by GearRattleService; calls hold a pointer.
#pragma once

#include <cstddef>
#include <string>
#include <utility>

#include "cache/cache.h"
#include "cache/single_flight.h"
#include "src/call_tracker.h"
#include "src/limits.h"
#include "src/metrics.h"
#include "src/worker_pool.h"

namespace gearrattle::server {

struct ServiceContext {
  ServiceContext(const ServiceLimits& limits_in, std::string cache_salt_in,
                 CacheBackend* backend_in, ServerMetrics* metrics_in, int workers,
                 std::size_t queue_capacity, int max_sweep_threads_in)
      : limits(limits_in),
        cache_salt(std::move(cache_salt_in)),
        max_sweep_threads(max_sweep_threads_in),
        backend(backend_in),
        metrics(metrics_in),
        cache(backend_in),
        pool(workers, queue_capacity, metrics_in) {}

  const ServiceLimits limits;
  const std::string cache_salt;
  const int max_sweep_threads;
  CacheBackend* const backend;  // not owned
  ServerMetrics* const metrics;  // not owned
  SingleFlightCache cache;
  CallTracker tracker;
  // Last: destroyed first, so that tasks still queued at shutdown run (and finish their
  // calls) while everything above is alive.
  WorkerPool pool;
};

}  // namespace gearrattle::server
