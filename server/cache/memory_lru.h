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

namespace gearrattle::server {

// Holds at most `capacity` entries (a count, not bytes: values are results of similar
// size), evicting the least recently used one. Get and Put are O(1) and thread-safe.
// A capacity of 0 stores nothing.
class MemoryLruCache final : public CacheBackend {
 public:
  explicit MemoryLruCache(std::size_t capacity);
  MemoryLruCache(const MemoryLruCache&) = delete;
  MemoryLruCache& operator=(const MemoryLruCache&) = delete;

  // A hit makes the entry the most recently used.
  std::optional<std::string> Get(const std::string& key) override;
  // Inserts or replaces, making the entry the most recently used.
  void Put(const std::string& key, const std::string& value) override;
  std::string Describe() const override;  // "memory(lru N)"

  std::size_t capacity() const { return capacity_; }
  std::size_t size() const;

 private:
  using Entry = std::pair<std::string, std::string>;  // key, value

  const std::size_t capacity_;
  mutable std::mutex mutex_;
  // Most recently used first. The index points into it and its keys view the keys
  // stored in the list nodes, which never move, so each key is held once.
  std::list<Entry> entries_;
  std::unordered_map<std::string_view, std::list<Entry>::iterator> index_;
};

}  // namespace gearrattle::server
