// The Redis backend against a real redis-server that each test starts on 127.0.0.1 (a
// free port, no persistence) and stops: round trips between replicas, corrupt values,
// expiry, Redis going away and coming back, and many threads at once.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cache/cache.h"
#include "cache/cache_entry.h"
#include "cache/redis_cache.h"

extern char** environ;

namespace gearrattle::server {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;

// A dead Redis must cost a call no more than its connect or command timeout (200-250 ms
// in RedisCacheOptions). This bound only says "did not hang": it is 8x those timeouts so
// that a loaded 2-core CI machine never trips it, while a call that waited for a TCP
// retransmission cycle (seconds) or for ever would.
constexpr auto kNoStall = std::chrono::seconds(2);

std::string RedisServerBinary() {
  if (const char* path = std::getenv("GEARRATTLE_REDIS_SERVER"); path != nullptr && *path) {
    return path;
  }
  for (const char* candidate : {"/usr/bin/redis-server", "/usr/local/bin/redis-server"}) {
    if (fs::exists(candidate)) return candidate;
  }
  throw std::runtime_error(
      "redis-server not found: install it (scripts/install-deps.sh) or set "
      "GEARRATTLE_REDIS_SERVER");
}

// A port nobody listens on right now: bound by the kernel, then released. Another
// process could take it in between; on a test machine that is rare enough.
int FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0) {
    ::close(fd);
    throw std::runtime_error("cannot bind a free port");
  }
  socklen_t length = sizeof(address);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length);
  ::close(fd);
  return ntohs(address.sin_port);
}

int ConnectLoopback(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Just enough of the Redis protocol (RESP) to look at and damage what the cache stored,
// without going through the code under test. One command per connection.
std::string RedisCommand(int port, const std::vector<std::string>& arguments) {
  // Appended piece by piece: `"*" + std::to_string(n)` trips a false -Wrestrict in GCC 12.
  std::string request("*");
  request.append(std::to_string(arguments.size())).append("\r\n");
  for (const std::string& argument : arguments) {
    request.append("$").append(std::to_string(argument.size())).append("\r\n");
    request.append(argument).append("\r\n");
  }
  const int fd = ConnectLoopback(port);
  if (fd < 0) throw std::runtime_error("cannot connect to redis on port " + std::to_string(port));
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  ::shutdown(fd, SHUT_WR);  // Redis answers, then sees the end and closes
  std::string reply;
  char buffer[4096];
  for (ssize_t n; (n = ::read(fd, buffer, sizeof(buffer))) > 0;) reply.append(buffer, n);
  ::close(fd);
  return reply;
}

// The payload of a bulk-string reply ("$5\r\nhello\r\n"); nullopt for nil ("$-1").
std::optional<std::string> BulkString(const std::string& reply) {
  if (!reply.starts_with("$") || reply.starts_with("$-1")) return std::nullopt;
  const std::size_t header_end = reply.find("\r\n");
  const std::size_t size = std::stoul(reply.substr(1, header_end - 1));
  return reply.substr(header_end + 2, size);
}

class RedisProcess {
 public:
  explicit RedisProcess(int port) : port_(port) { Start(); }
  ~RedisProcess() { Stop(SIGTERM); }
  RedisProcess(const RedisProcess&) = delete;
  RedisProcess& operator=(const RedisProcess&) = delete;

  int port() const { return port_; }
  std::string spec() const { return "redis://127.0.0.1:" + std::to_string(port_); }

  void Start() {
    const std::string binary = RedisServerBinary();
    const std::string port = std::to_string(port_);
    // No dump file, no append-only file: every start is an empty Redis in memory only.
    std::vector<std::string> arguments = {binary,        "--port",       port,
                                          "--bind",      "127.0.0.1",    "--save",
                                          "",            "--appendonly", "no",
                                          "--daemonize", "no",           "--loglevel",
                                          "warning",     "--dir",        fs::temp_directory_path()};
    std::vector<char*> argv;
    for (std::string& argument : arguments) argv.push_back(argument.data());
    argv.push_back(nullptr);
    // Its banner and warnings (overcommit) would bury the test's own output.
    posix_spawn_file_actions_t quiet;
    posix_spawn_file_actions_init(&quiet);
    posix_spawn_file_actions_addopen(&quiet, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    const int spawned = posix_spawn(&pid_, binary.c_str(), &quiet, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&quiet);
    if (spawned != 0) throw std::runtime_error("cannot start " + binary);
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    while (Clock::now() < deadline) {
      if (const int fd = ConnectLoopback(port_); fd >= 0) {
        ::close(fd);
        if (RedisCommand(port_, {"PING"}).starts_with("+PONG")) return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    Stop(SIGKILL);
    throw std::runtime_error("redis-server did not answer PING on port " + port);
  }

  void Stop(int signal) {
    if (pid_ <= 0) return;
    ::kill(pid_, signal);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }

 private:
  const int port_;
  pid_t pid_ = -1;
};

RedisCacheOptions FastOptions(int port) {
  RedisCacheOptions options;
  options.port = port;
  // Short backoff so that the reconnection test does not wait for the production cap.
  options.initial_backoff = std::chrono::milliseconds(50);
  options.max_backoff = std::chrono::milliseconds(200);
  return options;
}

constexpr const char* kKey = "3f1d0c0ffee";  // any hex key; the cache adds its prefix
std::string RedisKeyOf(const std::string& key) { return "gearrattle:steady:" + key; }

// ---------------------------------------------------------------------------------------
// The spec

TEST(ParseRedisSpec, ReadsHostAndPort) {
  std::string error;
  const std::optional<RedisCacheOptions> options = ParseRedisSpec("redis://cache.svc:6380", &error);
  ASSERT_TRUE(options.has_value()) << error;
  EXPECT_EQ(options->host, "cache.svc");
  EXPECT_EQ(options->port, 6380);
}

TEST(ParseRedisSpec, DefaultsThePortAndAcceptsATrailingSlashAndIpv6InBrackets) {
  std::string error;
  EXPECT_EQ(ParseRedisSpec("redis://redis/", &error)->port, 6379);
  const std::optional<RedisCacheOptions> v6 = ParseRedisSpec("redis://[::1]:7000", &error);
  ASSERT_TRUE(v6.has_value()) << error;
  EXPECT_EQ(v6->host, "::1");
  EXPECT_EQ(v6->port, 7000);
}

TEST(ParseRedisSpec, RejectsMalformedSpecsSayingWhatIsExpected) {
  for (const char* spec : {"redis://", "redis://:6379", "redis://host:", "redis://host:0",
                           "redis://host:65536", "redis://host:12x", "redis://host/1",
                           "redis://user:pw@host:1", "redis://::1:6379", "redis://[::1"}) {
    std::string error;
    EXPECT_FALSE(ParseRedisSpec(spec, &error).has_value()) << spec;
    EXPECT_THAT(error, HasSubstr(spec));
    EXPECT_THAT(error, HasSubstr("redis://HOST:PORT"));
  }
}

TEST(MakeCacheBackend, PutsTheMemoryLruInFrontOfRedisWithoutConnecting) {
  // Nothing listens there: making the backend must not need Redis.
  auto cache = MakeCacheBackend("redis://127.0.0.1:" + std::to_string(FreePort()), 16,
                                std::chrono::seconds(60));
  EXPECT_THAT(cache->Describe(), HasSubstr("ttl 60 s"));
  EXPECT_THAT(cache->Describe(), HasSubstr("(lru 16)"));
}

TEST(MakeCacheBackend, RejectsATtlForABackendOtherThanRedis) {
  EXPECT_THROW(MakeCacheBackend("memory", 16, std::chrono::seconds(60)), std::invalid_argument);
  EXPECT_THROW(MakeCacheBackend("redis://h:1", 16, std::chrono::seconds(-1)),
               std::invalid_argument);
}

// ---------------------------------------------------------------------------------------
// Sealed entries

TEST(CacheEntrySeal, OpensToTheValueItSealed) {
  const std::string value("binary\0value\nwith newlines", 26);
  std::string problem;
  EXPECT_EQ(OpenCacheEntry(SealCacheEntry(value), &problem), value);
  EXPECT_EQ(problem, "");
}

TEST(CacheEntrySeal, DetectsAFlippedByteTruncationAndForeignStrings) {
  const std::string sealed = SealCacheEntry("some result bytes");
  std::string flipped = sealed;
  flipped.back() ^= 0x01;
  std::string problem;
  EXPECT_EQ(OpenCacheEntry(flipped, &problem), std::nullopt);
  EXPECT_THAT(problem, HasSubstr("checksum"));
  EXPECT_EQ(OpenCacheEntry(sealed.substr(0, sealed.size() - 3), &problem), std::nullopt);
  EXPECT_EQ(OpenCacheEntry("plain value", &problem), std::nullopt);
  EXPECT_THAT(problem, HasSubstr("not a sealed cache entry"));
}

TEST(CacheEntrySeal, RejectsAnotherModelVersion) {
  std::string sealed = SealCacheEntry("v");
  const std::string version = CacheEntryModelVersion();
  sealed.replace(sealed.find(version), version.size(), "gearrattle-model-0/old");
  std::string problem;
  EXPECT_EQ(OpenCacheEntry(sealed, &problem), std::nullopt);
  EXPECT_THAT(problem, HasSubstr("model version"));
}

// ---------------------------------------------------------------------------------------
// Against a real Redis

TEST(RedisCache, AValuePutByOneReplicaIsReadByAnother) {
  RedisProcess redis(FreePort());
  RedisCache writer(FastOptions(redis.port()));
  RedisCache reader(FastOptions(redis.port()));
  EXPECT_EQ(reader.Get(kKey), std::nullopt);
  writer.Put(kKey, std::string("result\0bytes", 12));
  EXPECT_EQ(reader.Get(kKey), std::string("result\0bytes", 12));
  // Stored sealed, under the prefixed key, without expiry when no TTL is set.
  const std::optional<std::string> stored =
      BulkString(RedisCommand(redis.port(), {"GET", RedisKeyOf(kKey)}));
  ASSERT_TRUE(stored.has_value());
  EXPECT_TRUE(stored->starts_with("gearrattle-entry "));
  EXPECT_EQ(RedisCommand(redis.port(), {"TTL", RedisKeyOf(kKey)}), ":-1\r\n");
}

TEST(RedisCache, ACorruptValueIsAMissAndIsDeleted) {
  RedisProcess redis(FreePort());
  RedisCache cache(FastOptions(redis.port()));
  cache.Put(kKey, "a result");
  std::string stored = *BulkString(RedisCommand(redis.port(), {"GET", RedisKeyOf(kKey)}));
  stored.back() ^= 0x20;  // one flipped bit in the value
  ASSERT_EQ(RedisCommand(redis.port(), {"SET", RedisKeyOf(kKey), stored}), "+OK\r\n");

  EXPECT_EQ(cache.Get(kKey), std::nullopt);
  EXPECT_EQ(RedisCommand(redis.port(), {"EXISTS", RedisKeyOf(kKey)}), ":0\r\n");
  // Recomputed and stored again, it is served again.
  cache.Put(kKey, "a result");
  EXPECT_EQ(cache.Get(kKey), "a result");
}

TEST(RedisCache, AValueThatIsNotASealedEntryIsAMiss) {
  RedisProcess redis(FreePort());
  ASSERT_EQ(RedisCommand(redis.port(), {"SET", RedisKeyOf(kKey), "written by someone else"}),
            "+OK\r\n");
  RedisCache cache(FastOptions(redis.port()));
  EXPECT_EQ(cache.Get(kKey), std::nullopt);
}

TEST(RedisCache, EntriesExpireAfterTheTtl) {
  RedisProcess redis(FreePort());
  RedisCacheOptions options = FastOptions(redis.port());
  options.ttl = std::chrono::seconds(120);
  RedisCache cache(options);
  cache.Put(kKey, "v");
  // Redis reports the whole seconds left: 120 right after the SET, 119 if a second
  // boundary passed in between; anything in (0, 120] shows the TTL was set.
  const std::string reply = RedisCommand(redis.port(), {"TTL", RedisKeyOf(kKey)});
  ASSERT_TRUE(reply.starts_with(":")) << reply;
  const int seconds_left = std::stoi(reply.substr(1));
  EXPECT_GT(seconds_left, 0);
  EXPECT_LE(seconds_left, 120);
}

TEST(RedisCache, AnUnreachableRedisIsAQuickMissAndPutsAreDropped) {
  RedisCache cache(FastOptions(FreePort()));  // nothing listens there
  for (int i = 0; i < 20; ++i) {
    const auto start = Clock::now();
    cache.Put(kKey, "v");
    EXPECT_EQ(cache.Get(kKey), std::nullopt);
    EXPECT_LT(Clock::now() - start, kNoStall);
  }
  EXPECT_FALSE(cache.reachable());
}

TEST(RedisCache, DegradesToMissesWhileRedisIsDownAndReconnectsWhenItReturns) {
  RedisProcess redis(FreePort());
  RedisCache cache(FastOptions(redis.port()));
  cache.Put(kKey, "before");
  ASSERT_EQ(cache.Get(kKey), "before");  // a pooled connection now exists
  ASSERT_TRUE(cache.reachable());

  redis.Stop(SIGKILL);
  for (int i = 0; i < 20; ++i) {
    const auto start = Clock::now();
    EXPECT_EQ(cache.Get(kKey), std::nullopt);
    cache.Put("other", "dropped");
    EXPECT_LT(Clock::now() - start, kNoStall);
  }
  EXPECT_FALSE(cache.reachable());

  redis.Start();  // same port, empty (no persistence)
  cache.Put(kKey, "after");
  // The first calls after the restart may still fall in a backoff window (at most
  // max_backoff = 200 ms); 10 s is far beyond that.
  std::optional<std::string> value;
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (!(value = cache.Get(kKey)) && Clock::now() < deadline) {
    cache.Put(kKey, "after");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(value, "after");
  EXPECT_TRUE(cache.reachable());
  // What was put while Redis was down never reached it.
  EXPECT_EQ(RedisCommand(redis.port(), {"EXISTS", RedisKeyOf("other")}), ":0\r\n");
}

TEST(RedisCache, ARedisRestartBetweenCallsCostsNoMiss) {
  RedisProcess redis(FreePort());
  RedisCache cache(FastOptions(redis.port()));
  cache.Put(kKey, "before");
  ASSERT_EQ(cache.Get(kKey), "before");  // its connection is now pooled, and then closed:
  redis.Stop(SIGTERM);
  redis.Start();
  cache.Put(kKey, "after");  // the closed connection is replaced at once
  EXPECT_EQ(cache.Get(kKey), "after");
  EXPECT_TRUE(cache.reachable());
}

TEST(RedisCache, ServesManyThreadsAtOnce) {
  RedisProcess redis(FreePort());
  RedisCache cache(FastOptions(redis.port()));
  constexpr int kThreads = 8;
  constexpr int kKeysPerThread = 50;
  std::vector<std::thread> threads;
  std::vector<int> found(kThreads, 0);
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&cache, &found, t] {
      for (int k = 0; k < kKeysPerThread; ++k) {
        std::string key("t");  // appended piece by piece: see RedisCommand
        key.append(std::to_string(t)).append("k").append(std::to_string(k));
        cache.Put(key, key + "-value");
        if (cache.Get(key) == key + "-value") ++found[t];
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(found[t], kKeysPerThread) << "thread " << t;
  EXPECT_EQ(RedisCommand(redis.port(), {"DBSIZE"}),
            ":" + std::to_string(kThreads * kKeysPerThread) + "\r\n");
}

TEST(RedisCache, TheTieredCacheStillAnswersFromItsLruWhileRedisIsDown) {
  RedisProcess redis(FreePort());
  auto cache = MakeCacheBackend(redis.spec(), 16);
  cache->Put(kKey, "hot");
  redis.Stop(SIGKILL);
  EXPECT_EQ(cache->Get(kKey), "hot");
  EXPECT_EQ(cache->Get("cold"), std::nullopt);
}

}  // namespace
}  // namespace gearrattle::server
