// The server's operational counters, rendered in the Prometheus text exposition format
// (served at /metrics by metrics_http.h when --metrics-listen is given).
//
// Counting sits on the request path, so it must cost next to nothing: every counter is
// a relaxed std::atomic, and label sets (RPC method, cache tier) are slots of a
// fixed-capacity table found by name without a lock. Only the first use of a new name
// takes a mutex, to append it. A scrape reads the atomics one by one, so a snapshot may
// be a few events apart between series; Prometheus tolerates that.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>

#include <grpcpp/support/status.h>

#include "cache/cache_counters.h"

namespace gearrattle::server {

// Upper bounds (seconds) of the request latency histogram: from a Describe or a cache
// hit (well under a millisecond) to long simulations and sweeps (minutes).
inline constexpr std::array<double, 16> kLatencyBucketsS = {
    0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1,
    0.25,   0.5,   1.0,    2.5,   5.0,  10.0,  60.0,  300.0};

// gRPC status codes 0 (OK) .. 16 (UNAUTHENTICATED); anything else is counted as 2
// (UNKNOWN), which is what gRPC itself turns such a code into.
inline constexpr std::size_t kStatusCodes = 17;

struct MethodCounters {
  std::array<std::atomic<std::uint64_t>, kStatusCodes> by_code{};
  // Non-cumulative: bucket i counts latencies in (bound[i-1], bound[i]]; the last one
  // is (bound[last], +Inf). The exposition sums them up.
  std::array<std::atomic<std::uint64_t>, kLatencyBucketsS.size() + 1> latency_buckets{};
  std::atomic<std::uint64_t> latency_sum_ns{0};
};

// Slots named on first use. Names are never removed, so a pointer from Find() stays
// valid for the table's lifetime. When every slot is taken, further names share the
// last one, labelled "other": counts are never dropped.
template <typename Counters, std::size_t kCapacity>
class NamedSlots {
 public:
  static_assert(kCapacity >= 2);

  Counters& Find(std::string_view name) {
    if (Counters* found = FindExisting(name, size_.load(std::memory_order_acquire))) {
      return *found;
    }
    std::lock_guard lock(append_mutex_);
    const std::size_t size = size_.load(std::memory_order_relaxed);
    if (Counters* found = FindExisting(name, size)) return *found;
    if (size == kCapacity - 1) {
      names_[size] = "other";
      size_.store(kCapacity, std::memory_order_release);
    }
    if (size >= kCapacity - 1) return slots_[kCapacity - 1];
    names_[size] = std::string(name);
    size_.store(size + 1, std::memory_order_release);  // publishes names_[size]
    return slots_[size];
  }

  // Calls visit(name, counters) for every named slot, in order of first use.
  template <typename Visit>
  void ForEach(Visit visit) const {
    const std::size_t size = size_.load(std::memory_order_acquire);
    for (std::size_t i = 0; i < size; ++i) visit(names_[i], slots_[i]);
  }

 private:
  Counters* FindExisting(std::string_view name, std::size_t size) {
    for (std::size_t i = 0; i < size; ++i) {
      if (names_[i] == name) return &slots_[i];
    }
    return nullptr;
  }

  std::mutex append_mutex_;
  std::array<std::string, kCapacity> names_;
  std::array<Counters, kCapacity> slots_;
  std::atomic<std::size_t> size_{0};
};

class ServerMetrics final : public CacheCounters {
 public:
  // One finished RPC: its method ("Simulate", ...), final status and wall time.
  void RecordRequest(std::string_view method, grpc::StatusCode code, double seconds);

  // The counters of one cache tier ("memory", "sqlite", "redis", ...): look them up once
  // (when the tier is built) and count on the returned object.
  CacheTierCounters& CacheTier(std::string_view tier) { return tiers_.Find(tier); }
  CacheTierCounters& Tier(std::string_view tier) override { return CacheTier(tier); }

  // Worker pool jobs: accepted and waiting for a thread, and running on one.
  void JobQueued() { jobs_queued_.fetch_add(1, std::memory_order_relaxed); }
  void JobStarted() {
    jobs_queued_.fetch_sub(1, std::memory_order_relaxed);
    jobs_running_.fetch_add(1, std::memory_order_relaxed);
  }
  void JobFinished() { jobs_running_.fetch_sub(1, std::memory_order_relaxed); }

  // One steady state served (a SteadyState call or a sweep point), by where its result
  // came from: the cache, a computation of its own, or a concurrent identical one.
  enum class SteadySource { kCache, kComputed, kShared };
  void SteadyServed(SteadySource source) {
    steady_served_[static_cast<std::size_t>(source)].fetch_add(1, std::memory_order_relaxed);
  }

  // Simulate samples handed to gRPC for sending.
  void SamplesStreamed(std::uint64_t samples) {
    samples_streamed_.fetch_add(samples, std::memory_order_relaxed);
  }

  std::int64_t jobs_queued() const { return jobs_queued_.load(std::memory_order_relaxed); }
  std::int64_t jobs_in_flight() const { return jobs_running_.load(std::memory_order_relaxed); }
  std::uint64_t samples_streamed() const {
    return samples_streamed_.load(std::memory_order_relaxed);
  }

  // The whole exposition (text format 0.0.4), "# HELP" and "# TYPE" lines included.
  std::string RenderPrometheusText() const;

 private:
  // Room for the service's RPCs and a few more; beyond it they share "other".
  NamedSlots<MethodCounters, 16> methods_;
  NamedSlots<CacheTierCounters, 8> tiers_;
  std::atomic<std::int64_t> jobs_queued_{0};
  std::atomic<std::int64_t> jobs_running_{0};
  std::atomic<std::uint64_t> samples_streamed_{0};
  std::array<std::atomic<std::uint64_t>, 3> steady_served_{};
};



}  // namespace gearrattle::server
