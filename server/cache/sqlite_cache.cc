#include "cache/sqlite_cache.h"

#include <sqlite3.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <string_view>

#include "cache/cache_key.h"

namespace gearrattle::server {
namespace {

// Long enough to ride over another process's write to the same file, short enough
// that a request never waits noticeably on its cache.
constexpr int kBusyTimeoutMs = 2000;

constexpr const char* kCreateTable =
    "CREATE TABLE IF NOT EXISTS entries ("
    " key TEXT PRIMARY KEY NOT NULL,"
    " schema INTEGER NOT NULL,"
    " model_version TEXT NOT NULL,"
    " checksum TEXT NOT NULL,"
    " value BLOB NOT NULL,"
    " created_at INTEGER NOT NULL)";
constexpr const char* kSelect =
    "SELECT schema, model_version, checksum, value FROM entries WHERE key = ?1";
constexpr const char* kUpsert =
    "INSERT OR REPLACE INTO entries (key, schema, model_version, checksum, value, created_at)"
    " VALUES (?1, ?2, ?3, ?4, ?5, ?6)";
constexpr const char* kDelete = "DELETE FROM entries WHERE key = ?1";
// Deletes the oldest entries beyond ?1 (created_at, then insertion order).
constexpr const char* kPrune =
    "DELETE FROM entries WHERE rowid IN (SELECT rowid FROM entries ORDER BY created_at, rowid"
    " LIMIT max(0, (SELECT COUNT(*) FROM entries) - ?1))";

struct DatabaseCloser {
  void operator()(sqlite3* db) const { sqlite3_close_v2(db); }
};
using Database = std::unique_ptr<sqlite3, DatabaseCloser>;

struct StatementFinalizer {
  void operator()(sqlite3_stmt* statement) const { sqlite3_finalize(statement); }
};
using Statement = std::unique_ptr<sqlite3_stmt, StatementFinalizer>;

// One use of a prepared statement. Resetting at the end ends the read transaction a
// SELECT holds (which would otherwise stall WAL checkpoints) and clearing the
// bindings lets callers bind their own buffers with SQLITE_STATIC: none of them is
// referenced after the use.
class StatementUse {
 public:
  explicit StatementUse(const Statement& statement) : statement_(statement.get()) {}
  ~StatementUse() {
    sqlite3_reset(statement_);
    sqlite3_clear_bindings(statement_);
  }
  StatementUse(const StatementUse&) = delete;
  StatementUse& operator=(const StatementUse&) = delete;

  sqlite3_stmt* get() const { return statement_; }

 private:
  sqlite3_stmt* statement_;
};

int BindText(sqlite3_stmt* statement, int index, std::string_view text) {
  return sqlite3_bind_text64(statement, index, text.data(), text.size(), SQLITE_STATIC,
                             SQLITE_UTF8);
}

// Copies a text or blob column; NULL (and a zero-length blob, which SQLite reports
// as a null pointer) become the empty string.
std::string ColumnBytes(sqlite3_stmt* statement, int column) {
  const void* data = sqlite3_column_blob(statement, column);
  const int size = sqlite3_column_bytes(statement, column);  // after the pointer: see docs
  if (data == nullptr || size <= 0) return {};
  return std::string(static_cast<const char*>(data), static_cast<std::size_t>(size));
}

std::string ErrorText(sqlite3* db, int rc) {
  std::string text = sqlite3_errstr(rc);
  if (db != nullptr) {
    const char* message = sqlite3_errmsg(db);
    if (message != nullptr && text != message) text += std::string(": ") + message;
  }
  return text;
}

// Runs a statement that returns at most one text value (the PRAGMAs); stores it in
// *result when given.
int ExecuteStatement(sqlite3* db, const char* sql, std::string* result) {
  sqlite3_stmt* raw = nullptr;
  int rc = sqlite3_prepare_v2(db, sql, -1, &raw, nullptr);
  const Statement statement(raw);
  if (rc != SQLITE_OK) return rc;
  rc = sqlite3_step(statement.get());
  if (rc == SQLITE_ROW) {
    if (result != nullptr) *result = ColumnBytes(statement.get(), 0);
    while (rc == SQLITE_ROW) rc = sqlite3_step(statement.get());
  }
  return rc == SQLITE_DONE ? SQLITE_OK : rc;
}

int Prepare(sqlite3* db, const char* sql, Statement* statement) {
  sqlite3_stmt* raw = nullptr;
  const int rc = sqlite3_prepare_v3(db, sql, -1, SQLITE_PREPARE_PERSISTENT, &raw, nullptr);
  statement->reset(raw);
  return rc;
}

std::int64_t UnixSeconds() {
  return std::chrono::duration_cast<std::chrono::seconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

// Members are destroyed in reverse order: the statements before the database.
struct SqliteCache::Connection {
  Database db;
  Statement select;
  Statement upsert;
  Statement remove;
  Statement prune;
};

std::unique_ptr<SqliteCache> SqliteCache::Open(const std::string& path, std::string* error,
                                               std::int64_t max_entries) {
  std::string ignored;
  if (error == nullptr) error = &ignored;
  const auto fail = [&](const std::string& why) -> std::unique_ptr<SqliteCache> {
    *error = "sqlite:" + path + ": " + why;
    return nullptr;
  };

  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec) return fail("cannot create directory " + parent.string() + ": " + ec.message());
  }

  auto connection = std::make_unique<Connection>();
  sqlite3* raw = nullptr;
  // NOMUTEX: the connection is serialized by SqliteCache::mutex_ already.
  int rc = sqlite3_open_v2(path.c_str(), &raw,
                           SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                           nullptr);
  connection->db.reset(raw);  // SQLite hands out a handle even when opening fails
  sqlite3* db = connection->db.get();
  if (rc != SQLITE_OK) return fail("cannot open: " + ErrorText(db, rc));
  // A write-protected file opens read-only without an error; a cache that cannot
  // store is better replaced by the memory fallback, which can.
  if (sqlite3_db_readonly(db, "main") == 1) return fail("the file is read-only");
  sqlite3_busy_timeout(db, kBusyTimeoutMs);

  std::string journal_mode;
  rc = ExecuteStatement(db, "PRAGMA journal_mode=WAL", &journal_mode);
  if (rc != SQLITE_OK) return fail("cannot select WAL: " + ErrorText(db, rc));
  if (journal_mode != "wal") {
    // Still correct, only readers now wait for writers (e.g. on a network file system).
    spdlog::warn("cache sqlite:{}: journal mode is {}, not wal", path, journal_mode);
  }
  // With WAL, NORMAL cannot corrupt the file; a power cut may only lose the last
  // entries, which a cache recomputes.
  rc = ExecuteStatement(db, "PRAGMA synchronous=NORMAL", nullptr);
  if (rc != SQLITE_OK) return fail("cannot set synchronous: " + ErrorText(db, rc));
  rc = ExecuteStatement(db, kCreateTable, nullptr);
  if (rc != SQLITE_OK) return fail("cannot create the table: " + ErrorText(db, rc));

  for (const auto& [sql, statement] :
       {std::pair{kSelect, &connection->select}, std::pair{kUpsert, &connection->upsert},
        std::pair{kDelete, &connection->remove}, std::pair{kPrune, &connection->prune}}) {
    rc = Prepare(db, sql, statement);
    if (rc != SQLITE_OK) {
      return fail("cannot prepare \"" + std::string(sql) + "\": " + ErrorText(db, rc));
    }
  }
  return std::unique_ptr<SqliteCache>(
      new SqliteCache(path, std::move(connection), max_entries));
}

SqliteCache::SqliteCache(std::string path, std::unique_ptr<Connection> connection,
                         std::int64_t max_entries)
    : path_(std::move(path)), connection_(std::move(connection)), max_entries_(max_entries) {}

SqliteCache::~SqliteCache() = default;

std::optional<std::string> SqliteCache::Get(const std::string& key) {
  try {
    std::lock_guard<std::mutex> lock(mutex_);
    sqlite3* db = connection_->db.get();
    std::string problem;
    {
      const StatementUse use(connection_->select);
      int rc = BindText(use.get(), 1, key);
      if (rc == SQLITE_OK) rc = sqlite3_step(use.get());
      if (rc == SQLITE_DONE) return std::nullopt;
      if (rc != SQLITE_ROW) {
        spdlog::warn("cache sqlite:{}: read of {} failed: {}", path_, key, ErrorText(db, rc));
        return std::nullopt;
      }
      const std::int64_t schema = sqlite3_column_int64(use.get(), 0);
      const std::string model_version = ColumnBytes(use.get(), 1);
      const std::string checksum = ColumnBytes(use.get(), 2);
      std::string value = ColumnBytes(use.get(), 3);
      problem = CacheEntryProblem(schema, model_version, checksum, value);
      if (problem.empty()) return value;
    }
    spdlog::warn("cache sqlite:{}: dropping entry {}: {}", path_, key, problem);
    DeleteLocked(key);
  } catch (const std::exception& e) {
    spdlog::warn("cache sqlite:{}: read of {} failed: {}", path_, key, e.what());
  }
  return std::nullopt;
}

void SqliteCache::Put(const std::string& key, const std::string& value) {
  try {
    // Everything bound below outlives the statement use (bound with SQLITE_STATIC).
    const std::string checksum = Sha256Hex(value);
    const std::string model_version = CacheEntryModelVersion();
    const std::int64_t created_at = UnixSeconds();

    std::lock_guard<std::mutex> lock(mutex_);
    sqlite3* db = connection_->db.get();
    const StatementUse use(connection_->upsert);
    sqlite3_stmt* statement = use.get();
    // A single statement in autocommit mode is one transaction: a reader sees the old
    // entry or the new one, never a mix.
    int rc = BindText(statement, 1, key);
    if (rc == SQLITE_OK) rc = sqlite3_bind_int64(statement, 2, kCacheEntrySchemaVersion);
    if (rc == SQLITE_OK) rc = BindText(statement, 3, model_version);
    if (rc == SQLITE_OK) rc = BindText(statement, 4, checksum);
    if (rc == SQLITE_OK) {
      rc = sqlite3_bind_blob64(statement, 5, value.data(), value.size(), SQLITE_STATIC);
    }
    if (rc == SQLITE_OK) rc = sqlite3_bind_int64(statement, 6, created_at);
    if (rc == SQLITE_OK) rc = sqlite3_step(statement);
    if (rc != SQLITE_DONE) {
      spdlog::warn("cache sqlite:{}: write of {} ({} bytes) failed: {}", path_, key,
                   value.size(), ErrorText(db, rc));
    } else if (++writes_since_prune_ >= kPruneInterval) {
      writes_since_prune_ = 0;
      PruneLocked();
    }
  } catch (const std::exception& e) {
    spdlog::warn("cache sqlite:{}: write of {} failed: {}", path_, key, e.what());
  }
}

std::string SqliteCache::Describe() const { return "sqlite:" + path_; }

void SqliteCache::PruneLocked() {
  const StatementUse use(connection_->prune);
  int rc = sqlite3_bind_int64(use.get(), 1, max_entries_);
  if (rc == SQLITE_OK) rc = sqlite3_step(use.get());
  if (rc != SQLITE_DONE) {
    spdlog::warn("cache sqlite:{}: pruning to {} entries failed: {}", path_, max_entries_,
                 ErrorText(connection_->db.get(), rc));
  }
}

void SqliteCache::DeleteLocked(const std::string& key) {
  const StatementUse use(connection_->remove);
  int rc = BindText(use.get(), 1, key);
  if (rc == SQLITE_OK) rc = sqlite3_step(use.get());
  if (rc != SQLITE_DONE) {
    spdlog::warn("cache sqlite:{}: delete of {} failed: {}", path_, key,
                 ErrorText(connection_->db.get(), rc));
  }
}

}  // namespace gearrattle::server
