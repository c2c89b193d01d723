#include "cache/tiered_cache.h"

#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <utility>

namespace gearrattle::server {

TieredCache::TieredCache(std::size_t lru_entries, std::unique_ptr<CacheBackend> persistent,
                         CacheCounters* counters)
    : front_(lru_entries, MemoryLruCache::kDefaultMaxBytes,
             counters != nullptr ? counters : &own_counters_),
      persistent_(std::move(persistent)) {
  if (persistent_ == nullptr) {
    throw std::invalid_argument("TieredCache: the persistent backend is null");
  }
  CacheCounters& registry = counters != nullptr ? *counters : own_counters_;
  persistent_lookups_ = &registry.Tier(CacheTierName(persistent_->Describe()));
}

std::optional<std::string> TieredCache::Get(const std::string& key) {
  if (std::optional<std::string> value = front_.Get(key)) return value;
  std::optional<std::string> value = persistent_->Get(key);
  std::atomic<std::uint64_t>& counter =
      value.has_value() ? persistent_lookups_->hits : persistent_lookups_->misses;
  counter.fetch_add(1, std::memory_order_relaxed);
  if (value.has_value()) front_.Put(key, *value);
  return value;
}

void TieredCache::Put(const std::string& key, const std::string& value) {
  front_.Put(key, value);
  persistent_->Put(key, value);
}

std::string TieredCache::Describe() const {
  return persistent_->Describe() + " (lru " + std::to_string(front_.capacity()) + ")";
}

}  // namespace gearrattle::server
