#include "cache/memory_lru.h"

#include <algorithm>

namespace gearrattle::server {
namespace {

// Enough buckets up front for a typical bound without trusting a huge one blindly.
constexpr std::size_t kMaxInitialBuckets = 4096;

}  // namespace

MemoryLruCache::MemoryLruCache(std::size_t capacity) : capacity_(capacity) {
  index_.reserve(std::min(capacity, kMaxInitialBuckets));
}

std::optional<std::string> MemoryLruCache::Get(const std::string& key) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto found = index_.find(key);
  if (found == index_.end()) return std::nullopt;
  entries_.splice(entries_.begin(), entries_, found->second);
  return found->second->second;
}

void MemoryLruCache::Put(const std::string& key, const std::string& value) {
  if (capacity_ == 0) return;
  std::lock_guard<std::mutex> lock(mutex_);
  const auto found = index_.find(key);
  if (found != index_.end()) {
    found->second->second = value;
    entries_.splice(entries_.begin(), entries_, found->second);
    return;
  }
  if (entries_.size() == capacity_) {
    // Unindex before the node (and the key the index views) goes away.
    index_.erase(entries_.back().first);
    entries_.pop_back();
  }
  entries_.emplace_front(key, value);
  index_.emplace(entries_.front().first, entries_.begin());
}

std::string MemoryLruCache::Describe() const {
  return "memory(lru " + std::to_string(capacity_) + ")";
}

std::size_t MemoryLruCache::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return entries_.size();
}

}  // namespace gearrattle::server
