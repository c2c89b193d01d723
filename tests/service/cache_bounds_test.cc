// Memory bounds of the cache tiers: the LRU by bytes (its entry bound is covered in
// cache_test.cc) and the SQLite file by entries.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

#include "cache/memory_lru.h"
#include "cache/sqlite_cache.h"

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

TEST(SqliteCacheBound, PrunesTheOldestEntriesBeyondItsBound) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("gearrattle-prune-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    std::string error;
    auto cache = SqliteCache::Open((dir / "c.sqlite").string(), &error, /*max_entries=*/10);
    ASSERT_NE(cache, nullptr) << error;
    // Enough writes for a prune to run (every kPruneInterval writes).
    for (int i = 0; i < SqliteCache::kPruneInterval; ++i) {
      cache->Put("key" + std::to_string(i), "value");
    }
    int present = 0;
    for (int i = 0; i < SqliteCache::kPruneInterval; ++i) {
      present += cache->Get("key" + std::to_string(i)).has_value() ? 1 : 0;
    }
    EXPECT_EQ(present, 10);
    // The newest survive.
    EXPECT_TRUE(cache->Get("key" + std::to_string(SqliteCache::kPruneInterval - 1)).has_value());
    EXPECT_FALSE(cache->Get("key0").has_value());
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gearrattle::server
