// The LRU's byte bound (its entry bound is covered in cache_test.cc).
#include <gtest/gtest.h>

#include <string>

#include "cache/memory_lru.h"

namespace gearrattle::server {
namespace {

TEST(MemoryLruBytes, EvictsOldestEntriesWhenTheByteBoundIsReached) {
  MemoryLruCache cache(/*capacity=*/100, /*max_bytes=*/1000);
  const std::string value(300, 'v');
  cache.Put("a", value);
  cache.Put("b", value);
  cache.Put("c", value);
  EXPECT_EQ(cache.size(), 3u);
  EXPECT_EQ(cache.bytes(), 903u);
  ASSERT_TRUE(cache.Get("a").has_value());  // "a" is now the most recent
  cache.Put("d", value);                    // 1204 bytes: "b" (the oldest) must go
  EXPECT_FALSE(cache.Get("b").has_value());
  EXPECT_TRUE(cache.Get("a").has_value());
  EXPECT_TRUE(cache.Get("d").has_value());
  EXPECT_LE(cache.bytes(), 1000u);
}

TEST(MemoryLruBytes, DoesNotStoreAValueLargerThanTheBound) {
  MemoryLruCache cache(10, 100);
  cache.Put("small", "x");
  cache.Put("huge", std::string(200, 'x'));
  EXPECT_FALSE(cache.Get("huge").has_value());
  EXPECT_TRUE(cache.Get("small").has_value());
}

TEST(MemoryLruBytes, ReplacingAValueKeepsTheByteCountRight) {
  MemoryLruCache cache(10, 1000);
  cache.Put("k", std::string(500, 'x'));
  cache.Put("k", std::string(100, 'y'));
  EXPECT_EQ(cache.bytes(), 101u);
  EXPECT_EQ(cache.Get("k")->size(), 100u);
}

}  // namespace
}  // namespace gearrattle::server
