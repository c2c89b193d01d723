// The steady-state cache: opaque values (serialized results) under hex SHA-256 keys.
// Backends sit behind one interface; a failing backend must degrade to a miss (and a
// logged warning), never to an error for the client.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

namespace gearrattle::server {

class CacheBackend {
 public:
  virtual ~CacheBackend() = default;
  // nullopt on a miss, and on an entry that fails its checksum or version check (such an
  // entry is dropped so that it is recomputed).
  virtual std::optional<std::string> Get(const std::string& key) = 0;
  // Best effort: failures are logged and swallowed.
  virtual void Put(const std::string& key, const std::string& value) = 0;
  // e.g. "memory(lru 1024)", "sqlite:/path (lru 1024)", "none".
  virtual std::string Describe() const = 0;
};

// Parses a --cache specification: "sqlite:PATH", "memory" or "none". An empty spec
// selects sqlite at DefaultCachePath(). A SQLite file that cannot be opened logs a
// warning and falls back to the memory LRU (the server keeps serving).
std::unique_ptr<CacheBackend> MakeCacheBackend(const std::string& spec, std::size_t lru_entries);

// $XDG_CACHE_HOME/gearrattle/steady.sqlite, else ~/.cache/gearrattle/steady.sqlite.
std::string DefaultCachePath();

}  // namespace gearrattle::server
