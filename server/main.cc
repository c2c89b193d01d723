// gearrattle-server: flags and environment, the gRPC server with health and
// reflection, and a graceful shutdown on SIGTERM/SIGINT.
//
// Shutdown: health turns NOT_SERVING (load balancers stop routing here), new calls
// get UNAVAILABLE, calls in flight get --drain-seconds to finish, the rest are
// cancelled (they stop within milliseconds), then the server shuts down and the
// process exits 0.
#include <pthread.h>

#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "cache/cache.h"
#include "src/auth.h"
#include "src/metrics_http.h"
#include "src/service.h"

namespace {

using gearrattle::server::GearRattleService;
using gearrattle::server::ServiceConfig;

// Exit codes: 0 after a clean shutdown, 1 when the server cannot start, 2 for bad usage.
constexpr int kExitStartFailure = 1;
constexpr int kExitUsage = 2;

// After --drain-seconds (and the cancellation of what is left), how long cancelled calls
// get to finish and gRPC gets to close connections before it forces them.
constexpr auto kShutdownGrace = std::chrono::seconds(2);

struct Flags {
  std::string listen = "127.0.0.1:50051";
  std::string cache;  // empty: sqlite at DefaultCachePath()
  std::size_t cache_entries = 1024;
  std::int64_t cache_ttl_s = 0;  // redis:// only; 0: entries do not expire
  int workers = 0;
  std::size_t queue = 64;
  std::string log_level = "info";
  std::string cache_salt;
  std::uint64_t max_samples = 0;
  std::uint64_t max_sweep_points = 0;
  double max_sim_time = 0.0;
  double drain_seconds = 10.0;
  // Access (src/auth.h): TLS when both files are given, a bearer token when the file is.
  std::string tls_cert;
  std::string tls_key;
  std::string token_file;
  std::string metrics_listen;  // empty: no /metrics endpoint
};

// CLI11's PositiveNumber reports its range as "0 to 1.8e308"; this says what is meant.
CLI::Validator Positive() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double value = 0.0;
        try {
          value = std::stod(text);
        } catch (const std::exception&) {
          return "not a number: " + text;
        }
        return value > 0.0 ? std::string() : "must be > 0, got " + text;
      },
      "POSITIVE");
}

// "host:0" -> "host:PORT" once the port is known, so that scripts can connect.
std::string BoundAddress(const std::string& listen, int port) {
  if (listen.starts_with("unix:")) return listen;
  const std::size_t colon = listen.rfind(':');
  if (colon == std::string::npos) return listen + ":" + std::to_string(port);
  return listen.substr(0, colon + 1) + std::to_string(port);
}

// A peer that vanishes without closing its connection (a crashed host, a dropped NAT
// entry) would otherwise keep its calls, and the workers computing for them, until
// their deadlines, or for ever without one: a stalled stream and a long unary call
// send no data that could fail. Pings notice it within about 40 s (time + timeout);
// gRPC then cancels the calls, which stop their computations.
constexpr int kKeepaliveTimeMs = 30'000;
constexpr int kKeepaliveTimeoutMs = 10'000;
// The shortest interval between client pings the server accepts without data. gRPC's
// default, 5 minutes, answers a client keepalive of 30 s or so with GOAWAY
// "too_many_pings"; 10 s admits any sensible client setting.
constexpr int kMinClientPingIntervalMs = 10'000;

void AddKeepalive(grpc::ServerBuilder* builder) {
  builder->AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, kKeepaliveTimeMs);
  builder->AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, kKeepaliveTimeoutMs);
  // Idle connections too: a dead one still holds a socket. On the server this also
  // lets clients that keep idle connections alive ping at the interval below.
  builder->AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  // Unlimited pings without data: by default gRPC stops pinging after two of them
  // until data is sent, exactly the case of a stalled stream or a minutes-long unary
  // call.
  builder->AddChannelArgument(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, 0);
  builder->AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS,
                              kMinClientPingIntervalMs);
}

int Serve(const Flags& flags, const sigset_t& signals) {
  // Everything the process counts, for /metrics: the service and the cache tiers.
  gearrattle::server::ServerMetrics process_metrics;
  std::unique_ptr<gearrattle::server::CacheBackend> cache;
  try {
    cache = gearrattle::server::MakeCacheBackend(flags.cache, flags.cache_entries,
                                                 std::chrono::seconds(flags.cache_ttl_s),
                                                 &process_metrics);
  } catch (const std::invalid_argument& e) {
    std::cerr << "gearrattle-server: --cache: " << e.what() << "\n";
    return kExitUsage;
  }

  ServiceConfig config;
  if (flags.max_samples > 0) config.limits.max_samples_per_simulation = flags.max_samples;
  if (flags.max_sweep_points > 0) config.limits.max_sweep_points = flags.max_sweep_points;
  if (flags.max_sim_time > 0.0) config.limits.max_simulated_time_s = flags.max_sim_time;
  config.workers = flags.workers > 0 ? flags.workers
                                     : static_cast<int>(std::thread::hardware_concurrency());
  config.queue_capacity = flags.queue;
  config.cache_salt = flags.cache_salt;
  config.cache = cache.get();
  config.metrics = &process_metrics;
  std::shared_ptr<grpc::ServerCredentials> credentials;
  gearrattle::server::AccessOptions access{flags.tls_cert, flags.tls_key, ""};
  try {
    if (!flags.token_file.empty()) {
      access.token = gearrattle::server::ReadTokenFile(flags.token_file);
    }
    credentials = gearrattle::server::MakeServerCredentials(access);
  } catch (const std::runtime_error& e) {
    std::cerr << "gearrattle-server: " << e.what() << "\n";
    return kExitUsage;
  }
  GearRattleService service(config);

  // Before the gRPC port, so that a scrape never misses the first requests, and printed
  // before the "listening on" line that scripts wait for.
  std::unique_ptr<gearrattle::server::MetricsHttpServer> metrics;
  if (!flags.metrics_listen.empty()) {
    std::string error;
    metrics = gearrattle::server::MetricsHttpServer::Start(flags.metrics_listen, &process_metrics,
                                                           &error);
    if (metrics == nullptr) {
      spdlog::critical("--metrics-listen: {}", error);
      return kExitStartFailure;
    }
    std::cout << "gearrattle-server metrics at " << metrics->url() << std::endl;
  }

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(flags.listen, credentials, &port);
  AddKeepalive(&builder);
  builder.RegisterService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (server == nullptr || port == 0) {
    spdlog::critical("cannot listen on {}", flags.listen);
    return kExitStartFailure;
  }
  // The whole server ("") is registered by gRPC; name the service too, so that probes
  // may ask for either. Draining sets both to NOT_SERVING.
  server->GetHealthCheckService()->SetServingStatus(
      gearrattle::v1::GearRattle::service_full_name(), true);
  const std::string address = BoundAddress(flags.listen, port);
  spdlog::info("cache {}, {} workers, queue {}, {}", cache->Describe(), config.workers,
               config.queue_capacity, gearrattle::server::DescribeAccess(access));
  // Scripts wait for this exact line on stdout.
  std::cout << "gearrattle-server listening on " << address << std::endl;

  // The signals are blocked in every thread (see main), so this is the only place they
  // arrive: no work ever runs in a signal handler.
  int signal_number = 0;
  sigwait(&signals, &signal_number);
  // NOLINTNEXTLINE(concurrency-mt-unsafe): only this thread calls strsignal.
  spdlog::info("received {}; draining for up to {} s", strsignal(signal_number),
               flags.drain_seconds);

  server->GetHealthCheckService()->SetServingStatus(false);
  service.StartDraining();
  const auto drain = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(flags.drain_seconds));
  if (!service.WaitUntilIdle(drain)) {
    spdlog::warn("{} calls still running after {} s; cancelling them", service.active_calls(),
                 flags.drain_seconds);
    service.CancelAll();
    service.WaitUntilIdle(kShutdownGrace);
  }
  server->Shutdown(std::chrono::system_clock::now() + kShutdownGrace);
  server->Wait();
  spdlog::info("stopped");
  return 0;
}

}  // namespace

// What can escape main (CLI11 or spdlog set-up errors, bad_alloc) is a programming
// error at start-up, and terminate reports it.
// NOLINTNEXTLINE(bugprone-exception-escape)
int main(int argc, char** argv) {
  Flags flags;
  CLI::App app{"gearrattle-server: the GearRattle gRPC service (gearrattle.v1.GearRattle)",
               "gearrattle-server"};
  app.add_option("--listen", flags.listen, "address to listen on (host:port; port 0 picks one)")
      ->envname("GEARRATTLE_LISTEN")
      ->capture_default_str();
  app.add_option("--cache", flags.cache,
                 "steady-state cache: sqlite:PATH | redis://HOST:PORT | memory | none "
                 "(default: sqlite at " +
                     gearrattle::server::DefaultCachePath() + ")")
      ->envname("GEARRATTLE_CACHE");
  app.add_option("--cache-ttl", flags.cache_ttl_s,
                 "seconds a Redis entry lives (redis:// only; 0: until Redis evicts it)")
      ->envname("GEARRATTLE_CACHE_TTL")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{10} * 365 * 24 * 3600));
  app.add_option("--cache-entries", flags.cache_entries, "entries of the in-memory LRU tier")
      ->envname("GEARRATTLE_CACHE_ENTRIES")
      ->capture_default_str();
  app.add_option("--workers", flags.workers, "solver threads (default: hardware concurrency)")
      ->envname("GEARRATTLE_WORKERS")
      ->check(Positive());
  app.add_option("--queue", flags.queue,
                 "calls that may wait for a worker; more get RESOURCE_EXHAUSTED")
      ->envname("GEARRATTLE_QUEUE")
      ->capture_default_str();
  app.add_option("--log-level", flags.log_level, "trace|debug|info|warn|error|critical|off")
      ->envname("GEARRATTLE_LOG_LEVEL")
      ->capture_default_str()
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  app.add_option("--cache-salt", flags.cache_salt,
                 "mixed into every cache key; change it to invalidate a shared cache")
      ->envname("GEARRATTLE_CACHE_SALT");
  app.add_option("--max-samples", flags.max_samples,
                 "samples per Simulate stream (default 100000000)")
      ->envname("GEARRATTLE_MAX_SAMPLES")
      ->check(Positive());
  app.add_option("--max-sweep-points", flags.max_sweep_points,
                 "grid points per Sweep (default 100000)")
      ->envname("GEARRATTLE_MAX_SWEEP_POINTS")
      ->check(Positive());
  app.add_option("--max-sim-time", flags.max_sim_time,
                 "simulated seconds per Simulate call (default 10000)")
      ->envname("GEARRATTLE_MAX_SIM_TIME")
      ->check(Positive());
  app.add_option("--drain-seconds", flags.drain_seconds,
                 "on SIGTERM, how long calls in flight may run before they are cancelled")
      ->envname("GEARRATTLE_DRAIN_SECONDS")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--tls-cert", flags.tls_cert, "PEM certificate chain: serve TLS (with --tls-key)")
      ->envname("GEARRATTLE_TLS_CERT");
  app.add_option("--tls-key", flags.tls_key, "PEM private key of --tls-cert")
      ->envname("GEARRATTLE_TLS_KEY");
  app.add_option("--token-file", flags.token_file,
                 "file whose first line is the bearer token every call but health must send")
      ->envname("GEARRATTLE_TOKEN_FILE");
  app.add_option("--metrics-listen", flags.metrics_listen,
                 "serve Prometheus metrics at http://ADDR/metrics (HOST:PORT, or PORT for "
                 "127.0.0.1:PORT; default: off)")
      ->envname("GEARRATTLE_METRICS_LISTEN")
      ->check(CLI::Validator(gearrattle::server::MetricsHttpServer::CheckAddress, "ADDR"));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::cerr << "gearrattle-server: " << e.what() << "\nRun with --help for usage.\n";
    return kExitUsage;
  }

  spdlog::set_default_logger(spdlog::stderr_color_mt("gearrattle"));  // stdout is for scripts
  spdlog::set_level(spdlog::level::from_str(flags.log_level));

  // Block the shutdown signals before any thread exists, so that every thread inherits
  // the mask and Serve's sigwait is their only receiver.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  return Serve(flags, signals);
}
