// A bounded in-memory LRU: the front tier of every cache, and the whole cache for
// --cache memory or when the persistent backend cannot be opened.
#pragma once

#include <cstddef>
#include <list>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>

#include "cache/cache.h"
#include "cache/cache_counters.h"

namespace gearrattle::server {

// Holds at most `capacity` entries and at most `max_bytes` of keys and values, evicting
// the least recently used entries. Both bounds matter: most results are ~100 KB, but an
// orbit of high multiplicity is ~3 MB, so a count alone does not bound memory. Get and
// Put are O(1) (amortized for eviction) and thread-safe. A capacity of 0 stores nothing;
// a value larger than max_bytes is not stored.
class MemoryLruCache final : public CacheBackend {
 public:
  static constexpr std::size_t kDefaultMaxBytes = std::size_t{256} << 20;  // 256 MiB
  // Lookups are counted as tier "memory" in `counters` (its own when null).
  explicit MemoryLruCache(std::size_t capacity, std::size_t max_bytes = kDefaultMaxBytes,
                          CacheCounters* counters = nullptr);
  MemoryLruCache(const MemoryLruCache&) = delete;
  MemoryLruCache& operator=(const MemoryLruCache&) = delete;

  // A hit makes the entry the most recently used.
  std::optional<std::string> Get(const std::string& key) override;
  // Get without counting a miss.
  std::optional<std::string> GetIfInMemory(const std::string& key) override;
  // Inserts or replaces, making the entry the most recently used.
  void Put(const std::string& key, const std::string& value) override;
  std::string Describe() const override;  // "memory(lru N)"

  std::size_t capacity() const { return capacity_; }
  std::size_t size() const;
  std::size_t bytes() const;

 private:
  using Entry = std::pair<std::string, std::string>;  // key, value

  void EvictUntilWithinBounds();  // with mutex_ held
  std::optional<std::string> Find(const std::string& key, bool count_miss);

  const std::size_t capacity_;
  const std::size_t max_bytes_;
  LocalCacheCounters own_counters_;  // when built without counters
  CacheTierCounters& lookups_;
  mutable std::mutex mutex_;
  std::size_t bytes_ = 0;  // sum of key and value sizes held
  // Most recently used first. The index points into it and its keys view the keys
  // stored in the list nodes, which never move, so each key is held once.
  std::list<Entry> entries_;
  std::unordered_map<std::string_view, std::list<Entry>::iterator> index_;
};

}  // namespace gearrattle::server
