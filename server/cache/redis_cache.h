// The shared persistent backend: one Redis server for every replica, so that a result
// computed by one replica is a hit on all of them.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "cache/cache.h"

struct redisContext;  // hiredis stays out of this header
struct redisReply;

namespace gearrattle::server {

// Where Redis is and how long anything may wait for it. The timeouts are short on
// purpose: the cache only saves work, so a Redis that answers slowly or not at all must
// cost a request milliseconds, not seconds.
struct RedisCacheOptions {
  std::string host = "127.0.0.1";
  int port = 6379;
  // Entries expire after this long; zero keeps them until Redis evicts them (run Redis
  // with maxmemory and an LRU policy to bound it).
  std::chrono::seconds ttl{0};
  std::chrono::milliseconds connect_timeout{200};
  std::chrono::milliseconds command_timeout{250};
  // After a failure nothing is sent to Redis for a backoff that starts here and doubles
  // on each failed reconnection, up to the maximum; one success resets it.
  std::chrono::milliseconds initial_backoff{100};
  std::chrono::milliseconds max_backoff{2000};
  // Idle connections kept for reuse; more may be open briefly under load.
  std::size_t max_idle_connections = 8;
};

// "redis://HOST:PORT" (PORT defaults to 6379, a trailing "/" is accepted, an IPv6 host
// goes in brackets) into options with everything else defaulted; nullopt when `spec` is
// not of that form, with the reason in *error.
std::optional<RedisCacheOptions> ParseRedisSpec(const std::string& spec, std::string* error);

// Entries are stored under "gearrattle:steady:<key>" as SealCacheEntry strings, so that a
// value damaged or written by another version is detected, deleted and recomputed.
//
// Every Redis failure (refused, timed out, an error reply) is a miss for Get and a dropped
// value for Put, with a warning when Redis goes away and a note when it is back. While it
// is away no request waits for it: calls skip Redis at once, and a thread of the cache's
// own reconnects (connect and PING) with a backoff from initial_backoff doubling to
// max_backoff. Only the call that meets the failure pays for it (one timeout at most).
//
// hiredis contexts are not thread-safe: each call borrows a context of its own from a
// small pool (guarded by a mutex, which is never held while talking to Redis).
class RedisCache final : public CacheBackend {
 public:
  // Does not connect: the first call does (so a server starts even while Redis is down).
  explicit RedisCache(RedisCacheOptions options);
  ~RedisCache() override;
  RedisCache(const RedisCache&) = delete;
  RedisCache& operator=(const RedisCache&) = delete;

  std::optional<std::string> Get(const std::string& key) override;
  void Put(const std::string& key, const std::string& value) override;
  std::string Describe() const override;  // "redis://HOST:PORT" and " ttl N s" when set

  // False from a failure until the reconnection (or a command) succeeds.
  bool reachable() const;

 private:
  struct ContextDeleter {
    void operator()(redisContext* context) const;
  };
  using Context = std::unique_ptr<redisContext, ContextDeleter>;
  struct ReplyDeleter {
    void operator()(redisReply* reply) const;
  };
  using Reply = std::unique_ptr<redisReply, ReplyDeleter>;

  // Sends one command (its arguments as binary-safe strings) and returns the reply;
  // null when Redis is skipped or the command failed (logged by Failed). A pooled
  // connection that Redis has closed (a restart) is replaced by a new one once before
  // that counts as a failure; a timeout counts at once.
  Reply Command(const std::vector<std::string_view>& arguments);
  // One command's worth of exclusive access to a context, *pooled saying whether it
  // was reused; null when Redis is unreachable (the reconnector is at work) or cannot
  // be reached now.
  Context Acquire(bool* pooled);
  void Release(Context context);  // after a successful command
  void Failed(const std::string& what, const std::string& why);
  Context Connect(std::string* error) const;
  // The reconnector's loop: sleeps until Redis is marked unreachable, then tries to
  // connect and PING after each backoff until it succeeds or the cache is destroyed.
  void ReconnectWhileUnreachable();

  const RedisCacheOptions options_;
  const std::string key_prefix_;

  mutable std::mutex mutex_;  // guards everything below
  std::vector<Context> idle_;
  bool reachable_ = true;  // as far as we know; logged on each change
  bool stopping_ = false;
  std::condition_variable changed_;  // reachable_ or stopping_
  std::thread reconnector_;          // last: started once everything above exists
};

}  // namespace gearrattle::server
