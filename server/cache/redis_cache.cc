#include "cache/redis_cache.h"

#include <hiredis/hiredis.h>
#include <spdlog/spdlog.h>
#include <sys/time.h>

#include <algorithm>
#include <charconv>
#include <csignal>
#include <exception>
#include <string_view>
#include <system_error>
#include <utility>

#include "cache/cache_entry.h"

namespace gearrattle::server {
namespace {

constexpr std::string_view kRedisScheme = "redis://";
constexpr int kDefaultRedisPort = 6379;

timeval ToTimeval(std::chrono::milliseconds duration) {
  timeval tv{};
  tv.tv_sec = static_cast<time_t>(duration.count() / 1000);
  tv.tv_usec = static_cast<suseconds_t>((duration.count() % 1000) * 1000);
  return tv;
}

std::string HostForUrl(const std::string& host) {
  return host.find(':') == std::string::npos ? host : "[" + host + "]";
}

std::string ContextError(const redisContext* context) {
  if (context == nullptr) return "out of memory";
  return context->errstr[0] != '\0' ? std::string(context->errstr)
                                    : "error " + std::to_string(context->err);
}

// The connection was closed or reset by Redis (a restart, an idle timeout), as opposed
// to a timeout: worth one more try on a new connection.
bool ClosedByPeer(const redisContext* context) {
  return context->err == REDIS_ERR_EOF ||
         (context->err == REDIS_ERR_IO &&
          std::string_view(context->errstr).find("reset") != std::string_view::npos);
}

}  // namespace

std::optional<RedisCacheOptions> ParseRedisSpec(const std::string& spec, std::string* error) {
  const auto fail = [&](const std::string& why) -> std::optional<RedisCacheOptions> {
    *error = "cache spec \"" + spec + "\": " + why + "; expected redis://HOST:PORT";
    return std::nullopt;
  };
  if (!spec.starts_with(kRedisScheme)) return fail("not a redis:// address");
  std::string_view rest = std::string_view(spec).substr(kRedisScheme.size());
  if (rest.ends_with('/')) rest.remove_suffix(1);
  if (rest.find_first_of("/@?#") != std::string_view::npos) {
    return fail("paths, credentials and query strings are not supported");
  }
  RedisCacheOptions options;
  std::string_view port_text;
  if (rest.starts_with('[')) {  // [IPv6]:port
    const std::size_t close = rest.find(']');
    if (close == std::string_view::npos) return fail("unclosed '[' in the host");
    options.host = std::string(rest.substr(1, close - 1));
    rest.remove_prefix(close + 1);
    if (!rest.empty()) {
      if (!rest.starts_with(':')) return fail("unexpected text after the host");
      port_text = rest.substr(1);
      if (port_text.empty()) return fail("empty port");
    }
  } else {
    const std::size_t colon = rest.rfind(':');
    options.host = std::string(rest.substr(0, colon));
    if (colon != std::string_view::npos) {
      port_text = rest.substr(colon + 1);
      if (port_text.empty()) return fail("empty port");
    }
    if (options.host.find(':') != std::string::npos) {
      return fail("an IPv6 host must be written in brackets");
    }
  }
  if (options.host.empty()) return fail("no host");
  options.port = kDefaultRedisPort;
  if (!port_text.empty()) {
    int port = 0;
    const auto [end, status] =
        std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
    if (status != std::errc() || end != port_text.data() + port_text.size() || port < 1 ||
        port > 65535) {
      return fail("port \"" + std::string(port_text) + "\" is not in [1, 65535]");
    }
    options.port = port;
  }
  return options;
}

void RedisCache::ContextDeleter::operator()(redisContext* context) const { redisFree(context); }

void RedisCache::ReplyDeleter::operator()(redisReply* reply) const { freeReplyObject(reply); }

RedisCache::RedisCache(RedisCacheOptions options)
    : options_(std::move(options)), key_prefix_("gearrattle:steady:") {
  // hiredis writes with plain write(2): a write to a Redis that has just gone away would
  // otherwise raise SIGPIPE and kill the whole server instead of failing with EPIPE.
  std::signal(SIGPIPE, SIG_IGN);
  reconnector_ = std::thread([this] { ReconnectWhileUnreachable(); });
}

RedisCache::~RedisCache() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  reconnector_.join();
}

void RedisCache::ReconnectWhileUnreachable() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    changed_.wait(lock, [this] { return stopping_ || !reachable_; });
    std::chrono::milliseconds backoff = options_.initial_backoff;
    while (!stopping_ && !reachable_) {
      if (changed_.wait_for(lock, backoff, [this] { return stopping_ || reachable_; })) break;
      lock.unlock();
      std::string error;
      Context context = Connect(&error);
      bool answered = false;
      if (context != nullptr) {
        const Reply pong(static_cast<redisReply*>(redisCommand(context.get(), "PING")));
        answered = pong != nullptr && pong->type == REDIS_REPLY_STATUS;
        if (!answered) {
          error = pong == nullptr ? ContextError(context.get())
                                  : "PING answered " + std::string(pong->str, pong->len);
        }
      }
      lock.lock();
      if (answered) {
        spdlog::info("cache {}: reachable again", Describe());
        reachable_ = true;
        if (idle_.size() < options_.max_idle_connections) idle_.push_back(std::move(context));
      } else {
        backoff = std::min(backoff * 2, options_.max_backoff);
        spdlog::debug("cache {}: reconnection failed: {}; next attempt in {} ms", Describe(),
                      error, backoff.count());
      }
    }
  }
}

std::string RedisCache::Describe() const {
  std::string text =
      std::string(kRedisScheme) + HostForUrl(options_.host) + ":" + std::to_string(options_.port);
  if (options_.ttl.count() > 0) text += " ttl " + std::to_string(options_.ttl.count()) + " s";
  return text;
}

bool RedisCache::reachable() const {
  std::lock_guard lock(mutex_);
  return reachable_;
}

RedisCache::Context RedisCache::Connect(std::string* error) const {
  Context context(redisConnectWithTimeout(options_.host.c_str(), options_.port,
                                          ToTimeval(options_.connect_timeout)));
  if (context == nullptr || context->err != 0) {
    *error = ContextError(context.get());
    return nullptr;
  }
  if (redisSetTimeout(context.get(), ToTimeval(options_.command_timeout)) != REDIS_OK) {
    *error = "cannot set the command timeout: " + ContextError(context.get());
    return nullptr;
  }
  // Notices a peer that vanished without closing (a dead host) on idle pooled connections.
  redisEnableKeepAlive(context.get());
  return context;
}

RedisCache::Context RedisCache::Acquire(bool* pooled) {
  *pooled = false;
  {
    std::lock_guard lock(mutex_);
    if (!idle_.empty()) {
      Context context = std::move(idle_.back());
      idle_.pop_back();
      *pooled = true;
      return context;
    }
    if (!reachable_) return nullptr;
  }
  std::string error;
  Context context = Connect(&error);
  if (context == nullptr) Failed("connect", error);
  return context;
}

void RedisCache::Release(Context context) {
  std::lock_guard lock(mutex_);
  if (!reachable_) {  // a command that began before the failure has just succeeded
    spdlog::info("cache {}: reachable again", Describe());
    reachable_ = true;
  }
  if (idle_.size() < options_.max_idle_connections) idle_.push_back(std::move(context));
}

void RedisCache::Failed(const std::string& what, const std::string& why) {
  {
    std::lock_guard lock(mutex_);
    if (reachable_) {
      spdlog::warn(
          "cache {}: {} failed: {}; serving without it (computing), reconnecting with "
          "backoff from {} ms to {} ms",
          Describe(), what, why, options_.initial_backoff.count(), options_.max_backoff.count());
    }
    reachable_ = false;
    // The pooled connections went to the same server and are most likely dead too.
    idle_.clear();
  }
  changed_.notify_all();
}

RedisCache::Reply RedisCache::Command(const std::vector<std::string_view>& arguments) {
  std::vector<const char*> argv;
  std::vector<std::size_t> sizes;
  for (std::string_view argument : arguments) {
    argv.push_back(argument.data());
    sizes.push_back(argument.size());
  }
  for (bool first_try = true;; first_try = false) {
    bool pooled = false;
    Context context = Acquire(&pooled);
    if (context == nullptr) return nullptr;
    Reply reply(static_cast<redisReply*>(
        redisCommandArgv(context.get(), static_cast<int>(argv.size()), argv.data(), sizes.data())));
    if (reply != nullptr) {
      // An error reply (e.g. LOADING while Redis reads its dump, OOM under maxmemory
      // with noeviction) leaves the connection usable; the caller reports it.
      Release(std::move(context));
      return reply;
    }
    if (!(pooled && first_try && ClosedByPeer(context.get()))) {
      Failed(std::string(arguments.front()), ContextError(context.get()));
      return nullptr;
    }
  }
}

std::optional<std::string> RedisCache::Get(const std::string& key) {
  try {
    const std::string redis_key = key_prefix_ + key;
    const Reply reply = Command({"GET", redis_key});
    if (reply == nullptr || reply->type == REDIS_REPLY_NIL) return std::nullopt;
    if (reply->type != REDIS_REPLY_STRING) {
      spdlog::warn("cache {}: read of {} failed: {}", Describe(), key,
                   reply->type == REDIS_REPLY_ERROR
                       ? std::string(reply->str, reply->len)
                       : "reply of type " + std::to_string(reply->type));
      return std::nullopt;
    }
    std::string problem;
    std::optional<std::string> value =
        OpenCacheEntry(std::string_view(reply->str, reply->len), &problem);
    if (value.has_value()) return value;
    spdlog::warn("cache {}: dropping entry {}: {}", Describe(), key, problem);
    Command({"DEL", redis_key});
  } catch (const std::exception& e) {
    spdlog::warn("cache {}: read of {} failed: {}", Describe(), key, e.what());
  }
  return std::nullopt;
}

void RedisCache::Put(const std::string& key, const std::string& value) {
  try {
    const std::string redis_key = key_prefix_ + key;
    const std::string sealed = SealCacheEntry(value);
    const std::string seconds = std::to_string(options_.ttl.count());
    const Reply reply = options_.ttl.count() > 0
                            ? Command({"SET", redis_key, sealed, "EX", seconds})
                            : Command({"SET", redis_key, sealed});
    // A refused write (e.g. OOM under noeviction): the result is simply not shared.
    if (reply != nullptr && reply->type == REDIS_REPLY_ERROR) {
      spdlog::warn("cache {}: write of {} ({} bytes) refused: {}", Describe(), key, sealed.size(),
                   std::string(reply->str, reply->len));
    }
  } catch (const std::exception& e) {
    spdlog::warn("cache {}: write of {} failed: {}", Describe(), key, e.what());
  }
}

}  // namespace gearrattle::server
