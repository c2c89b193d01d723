// The memory LRU in front of a persistent backend.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "cache/cache.h"
#include "cache/memory_lru.h"
#include "cache/cache_counters.h"

namespace gearrattle::server {

// Read-through: a hit in the persistent backend is copied into the LRU, so that a hot
// key is read from (and checksummed by) the backend once. Write-through: Put stores in
// both. Thread-safe when the persistent backend is.
//
// Metrics: the LRU counts its own lookups (tier "memory"); lookups that reach the
// persistent backend are counted here under the tier CacheTierName(Describe()) gives
// it ("sqlite", "redis", ...), so a new backend is labelled without further code.
class TieredCache final : public CacheBackend {
 public:
  // `persistent` must not be null; `counters` may be (the tiers then count for
  // themselves).
  TieredCache(std::size_t lru_entries, std::unique_ptr<CacheBackend> persistent,
              CacheCounters* counters = nullptr);

  std::optional<std::string> Get(const std::string& key) override;
  // The LRU's entry, if it holds one.
  std::optional<std::string> GetIfInMemory(const std::string& key) override {
    return front_.GetIfInMemory(key);
  }
  void Put(const std::string& key, const std::string& value) override;
  std::string Describe() const override;  // "<persistent> (lru N)"

 private:
  LocalCacheCounters own_counters_;  // when built without counters
  MemoryLruCache front_;
  const std::unique_ptr<CacheBackend> persistent_;
  CacheTierCounters* persistent_lookups_ = nullptr;
};

}  // namespace gearrattle::server
