// Where the cache tiers count their hits and misses. The cache knows only this
// interface; the server's metrics (src/metrics.h) implement it and are handed to the
// tiers when the cache is built, so no process-wide registry is involved.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <string_view>

namespace gearrattle::server {

struct CacheTierCounters {
  std::atomic<std::uint64_t> hits{0};
  std::atomic<std::uint64_t> misses{0};
};

class CacheCounters {
 public:
  virtual ~CacheCounters() = default;
  // The counters of one tier ("memory", "sqlite", "redis", ...): looked up once, when
  // the tier is built; they must live as long as the tier.
  virtual CacheTierCounters& Tier(std::string_view tier) = 0;
};

// A tier's counters kept by the tier itself, for a cache built without metrics.
class LocalCacheCounters final : public CacheCounters {
 public:
  CacheTierCounters& Tier(std::string_view /*tier*/) override { return counters_; }

 private:
  CacheTierCounters counters_;
};

// The label value a cache backend's Describe() text stands for: its leading run of
// [a-z0-9_] ("sqlite:/var/x (lru 8)" -> "sqlite", "redis://h:6379" -> "redis",
// "memory(lru 8)" -> "memory"); "unknown" when there is none.
std::string CacheTierName(std::string_view describe);

}  // namespace gearrattle::server
