#include "cache/memory_lru.h"

#include <algorithm>

namespace gearrattle::server {
namespace {

// Enough buckets up front for a typical bound without trusting a huge one blindly.
constexpr std::size_t kMaxInitialBuckets = 4096;

}  // namespace

MemoryLruCache::MemoryLruCache(std::size_t capacity, std::size_t max_bytes,
                               CacheCounters* counters)
    : capacity_(capacity),
      max_bytes_(max_bytes),
      lookups_((counters != nullptr ? *counters : own_counters_).Tier("memory")) {
  index_.reserve(std::min(capacity, kMaxInitialBuckets));
}

std::optional<std::string> MemoryLruCache::Get(const std::string& key) {
  return Find(key, /*count_miss=*/true);
}

std::optional<std::string> MemoryLruCache::GetIfInMemory(const std::string& key) {
  return Find(key, /*count_miss=*/false);
}

std::optional<std::string> MemoryLruCache::Find(const std::string& key, bool count_miss) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto found = index_.find(key);
  if (found == index_.end()) {
    if (count_miss) lookups_.misses.fetch_add(1, std::memory_order_relaxed);
    return std::nullopt;
  }
  lookups_.hits.fetch_add(1, std::memory_order_relaxed);
  entries_.splice(entries_.begin(), entries_, found->second);
  return found->second->second;
}

void MemoryLruCache::Put(const std::string& key, const std::string& value) {
  if (capacity_ == 0 || key.size() + value.size() > max_bytes_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  const auto found = index_.find(key);
  if (found != index_.end()) {
    bytes_ = bytes_ - found->second->second.size() + value.size();
    found->second->second = value;
    entries_.splice(entries_.begin(), entries_, found->second);
  } else {
    entries_.emplace_front(key, value);
    index_.emplace(entries_.front().first, entries_.begin());
    bytes_ += key.size() + value.size();
  }
  EvictUntilWithinBounds();
}

void MemoryLruCache::EvictUntilWithinBounds() {
  // The newest entry fits by itself (checked in Put), so this never evicts it.
  while (entries_.size() > capacity_ || bytes_ > max_bytes_) {
    const Entry& oldest = entries_.back();
    bytes_ -= oldest.first.size() + oldest.second.size();
    // Unindex before the node (and the key the index views) goes away.
    index_.erase(oldest.first);
    entries_.pop_back();
  }
}

std::string MemoryLruCache::Describe() const {
  return "memory(lru " + std::to_string(capacity_) + ")";
}

std::size_t MemoryLruCache::bytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return bytes_;
}

std::size_t MemoryLruCache::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return entries_.size();
}

}  // namespace gearrattle::server
