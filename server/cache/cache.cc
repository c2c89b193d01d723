// MakeCacheBackend and DefaultCachePath (cache.h): the choice of backend from a flag.
#include "cache/cache.h"

#include <spdlog/spdlog.h>

#include <cstdlib>
#include <optional>
#include <filesystem>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <utility>

#include "cache/memory_lru.h"
#include "cache/redis_cache.h"
#include "cache/sqlite_cache.h"
#include "cache/tiered_cache.h"

namespace gearrattle::server {
namespace {

constexpr std::string_view kSqlitePrefix = "sqlite:";
constexpr std::string_view kRedisPrefix = "redis://";

// --cache none: every lookup misses and nothing is kept.
class NullCache final : public CacheBackend {
 public:
  std::optional<std::string> Get(const std::string&) override { return std::nullopt; }
  void Put(const std::string&, const std::string&) override {}
  std::string Describe() const override { return "none"; }
};

// The memory LRU standing in for a persistent backend that could not be opened; it
// says so in Describe() so that the health report and the startup log show it.
class FallbackCache final : public CacheBackend {
 public:
  FallbackCache(std::size_t lru_entries, std::string unavailable, CacheCounters* counters)
      : lru_(lru_entries, MemoryLruCache::kDefaultMaxBytes, counters),
        unavailable_(std::move(unavailable)) {}

  std::optional<std::string> Get(const std::string& key) override { return lru_.Get(key); }
  void Put(const std::string& key, const std::string& value) override { lru_.Put(key, value); }
  std::string Describe() const override {
    return lru_.Describe() + " instead of " + unavailable_;
  }

 private:
  MemoryLruCache lru_;
  const std::string unavailable_;
};

// The XDG base directory spec ignores relative values.
std::filesystem::path AbsoluteDirectoryFromEnvironment(const char* name) {
  // NOLINTNEXTLINE(concurrency-mt-unsafe): read at start-up; nothing here calls setenv.
  const char* value = std::getenv(name);
  if (value == nullptr || *value == '\0') return {};
  std::filesystem::path path(value);
  return path.is_absolute() ? path : std::filesystem::path();
}

}  // namespace

std::string DefaultCachePath() {
  std::filesystem::path base = AbsoluteDirectoryFromEnvironment("XDG_CACHE_HOME");
  if (base.empty()) {
    const std::filesystem::path home = AbsoluteDirectoryFromEnvironment("HOME");
    // Without a home (some service managers), the temp directory still gives a cache
    // that survives restarts of the server, if not of the machine.
    if (home.empty()) {
      // Never throws: this also runs for --help, with whatever TMPDIR the caller has
      // (a missing directory makes the throwing overload fail).
      std::error_code error;
      base = std::filesystem::temp_directory_path(error);
      if (error || base.empty()) base = "/tmp";
    } else {
      base = home / ".cache";
    }
  }
  return (base / "gearrattle" / "steady.sqlite").string();
}

std::unique_ptr<CacheBackend> MakeCacheBackend(const std::string& spec, std::size_t lru_entries,
                                               std::chrono::seconds redis_ttl,
                                               CacheCounters* counters) {
  if (redis_ttl.count() < 0) {
    throw std::invalid_argument("a cache TTL must be >= 0 s (0: no expiry), got " +
                                std::to_string(redis_ttl.count()) + " s");
  }
  if (spec.starts_with(kRedisPrefix)) {
    std::string error;
    std::optional<RedisCacheOptions> options = ParseRedisSpec(spec, &error);
    if (!options) throw std::invalid_argument(error);
    options->ttl = redis_ttl;
    return std::make_unique<TieredCache>(lru_entries, std::make_unique<RedisCache>(*options),
                                         counters);
  }
  if (redis_ttl.count() != 0) {
    throw std::invalid_argument("a cache TTL (" + std::to_string(redis_ttl.count()) +
                                " s) applies to a redis:// cache only, not to \"" + spec + "\"");
  }
  if (spec == "none") return std::make_unique<NullCache>();
  if (spec == "memory") {
    return std::make_unique<MemoryLruCache>(lru_entries, MemoryLruCache::kDefaultMaxBytes, counters);
  }

  std::string path;
  if (spec.empty()) {
    path = DefaultCachePath();
  } else if (spec.starts_with(kSqlitePrefix)) {
    path = spec.substr(kSqlitePrefix.size());
    if (path.empty()) {
      throw std::invalid_argument("cache spec \"" + spec +
                                  "\": sqlite: needs a file path, e.g. sqlite:" +
                                  DefaultCachePath());
    }
  } else {
    throw std::invalid_argument("cache spec \"" + spec +
                                "\": must be sqlite:PATH, redis://HOST:PORT, memory, none, "
                                "or empty for sqlite:" +
                                DefaultCachePath());
  }

  std::string error;
  std::unique_ptr<SqliteCache> sqlite = SqliteCache::Open(path, &error);
  if (sqlite == nullptr) {
    spdlog::warn("cache {}; falling back to the memory LRU ({} entries), results will not "
                 "persist across restarts",
                 error, lru_entries);
    return std::make_unique<FallbackCache>(lru_entries, error, counters);
  }
  return std::make_unique<TieredCache>(lru_entries, std::move(sqlite), counters);
}

}  // namespace gearrattle::server
