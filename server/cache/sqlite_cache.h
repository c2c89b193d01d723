// The embedded persistent backend: one SQLite file (WAL), shared safely by several
// processes on one host and surviving restarts.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "cache/cache.h"
#include "cache/cache_entry.h"

namespace gearrattle::server {

// Table `entries` (key TEXT PRIMARY KEY, schema INTEGER, model_version TEXT,
// checksum TEXT, value BLOB, created_at INTEGER), where checksum is Sha256Hex(value)
// and created_at is in seconds since the Unix epoch.
//
// Every SQLite error after opening is logged with spdlog::warn and swallowed: Get
// reports a miss and Put drops the value, so that the service keeps answering by
// computing. One connection guarded by a mutex serves all threads.
class SqliteCache final : public CacheBackend {
 public:
  // Opens `path` for reading and writing, creating the file, its parent directories
  // and the table as needed. Returns nullptr and explains in *error (which may be
  // null) when that fails, including when the file could only be opened read-only.
  // At most `max_entries` are kept: past that the oldest (by creation time) are pruned,
  // checked every kPruneInterval writes, so the file cannot grow without bound.
  static constexpr std::int64_t kDefaultMaxEntries = 20000;  // ~2 GB at ~100 KB a result
  static constexpr int kPruneInterval = 64;
  static std::unique_ptr<SqliteCache> Open(const std::string& path, std::string* error,
                                           std::int64_t max_entries = kDefaultMaxEntries);
  ~SqliteCache() override;
  SqliteCache(const SqliteCache&) = delete;
  SqliteCache& operator=(const SqliteCache&) = delete;

  // An entry whose schema, model version or checksum does not match is deleted and
  // reported as a miss, so that it is recomputed and overwritten.
  std::optional<std::string> Get(const std::string& key) override;
  // Insert or replace, in a transaction of its own.
  void Put(const std::string& key, const std::string& value) override;
  std::string Describe() const override;  // "sqlite:PATH"

  const std::string& path() const { return path_; }

 private:
  struct Connection;  // keeps sqlite3.h out of this header
  SqliteCache(std::string path, std::unique_ptr<Connection> connection,
              std::int64_t max_entries);

  void DeleteLocked(const std::string& key);
  void PruneLocked();

  const std::string path_;
  std::mutex mutex_;  // guards connection_ and its prepared statements
  std::unique_ptr<Connection> connection_;
  const std::int64_t max_entries_;
  int writes_since_prune_ = 0;
};

}  // namespace gearrattle::server
