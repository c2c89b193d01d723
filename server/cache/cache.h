// The steady-state cache: opaque values (serialized results) under hex SHA-256 keys.
// Backends sit behind one interface; a failing backend must degrade to a miss (and a
// logged warning), never to an error for the client.
#pragma once

#include <chrono>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "cache/cache_counters.h"

namespace gearrattle::server {

class CacheBackend {
 public:
  virtual ~CacheBackend() = default;
  // nullopt on a miss, and on an entry that fails its checksum or version check (such an
  // entry is dropped so that it is recomputed).
  virtual std::optional<std::string> Get(const std::string& key) = 0;
  // Served from memory or not at all: never waits on a disk or a network, so a gRPC
  // thread may call it. A miss here is not counted (the Get that follows counts it);
  // a backend without a memory tier always misses.
  virtual std::optional<std::string> GetIfInMemory(const std::string& /*key*/) {
    return std::nullopt;
  }
  // Best effort: failures are logged and swallowed.
  virtual void Put(const std::string& key, const std::string& value) = 0;
  // e.g. "memory(lru 1024)", "sqlite:/path (lru 1024)", "none".
  virtual std::string Describe() const = 0;
};

// Parses a --cache specification: "sqlite:PATH", "redis://HOST:PORT", "memory" or
// "none". An empty spec
// selects sqlite at DefaultCachePath(). SQLite comes with a memory LRU of lru_entries
// in front; "memory" is that LRU alone; "none" stores nothing. A SQLite file that
// cannot be opened for writing logs a warning and falls back to the memory LRU (the
// server keeps serving); Describe() then says "memory(lru N) instead of sqlite:PATH:
// <reason>". Redis comes with the same LRU in front; it is not contacted here, and while
// it is unreachable lookups miss (see RedisCache). `redis_ttl` > 0 makes Redis entries
// expire; it is only accepted with a redis:// spec. Any other spec throws
// std::invalid_argument naming it and the accepted forms, so that the server can
// validate its flag with this function.
// `counters` (may be null) receives each tier's hits and misses.
std::unique_ptr<CacheBackend> MakeCacheBackend(const std::string& spec, std::size_t lru_entries,
                                               std::chrono::seconds redis_ttl = {},
                                               CacheCounters* counters = nullptr);

// $XDG_CACHE_HOME/gearrattle/steady.sqlite, else ~/.cache/gearrattle/steady.sqlite
// (relative values of either variable are ignored, as the XDG spec says), else
// <temp dir>/gearrattle/steady.sqlite.
std::string DefaultCachePath();

}  // namespace gearrattle::server
