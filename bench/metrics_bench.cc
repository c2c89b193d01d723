// What the /metrics counting costs on the request path (server/src/metrics.h), to set
// against the cheapest request the server answers (a cached SteadyState, about 0.2 ms
// end to end in the request log). Run: build/release/bin/gearrattle-metrics-bench
#include <benchmark/benchmark.h>

#include <string>

#include "src/metrics.h"

namespace {

using gearrattle::server::ServerMetrics;

// One finished RPC: method slot lookup by name, code counter, latency bucket, sum.
// Threads share one ServerMetrics, as the gRPC and worker threads of a server do.
void BM_RecordRequest(benchmark::State& state) {
  static ServerMetrics metrics;
  for (auto _ : state) {
    metrics.RecordRequest("SteadyState", grpc::StatusCode::OK, 0.0002);
  }
}
BENCHMARK(BM_RecordRequest)->Threads(1)->Threads(2)->UseRealTime();

// A cache tier lookup counted: the counters are found once, then one increment.
void BM_CacheTierCount(benchmark::State& state) {
  static ServerMetrics metrics;
  gearrattle::server::CacheTierCounters& tier = metrics.CacheTier("memory");
  for (auto _ : state) {
    tier.hits.fetch_add(1, std::memory_order_relaxed);
  }
}
BENCHMARK(BM_CacheTierCount)->Threads(1)->Threads(2)->UseRealTime();

// A scrape with the four methods and three tiers of a running server.
void BM_RenderPrometheusText(benchmark::State& state) {
  ServerMetrics metrics;
  for (const char* method : {"Simulate", "SteadyState", "Sweep", "Describe"}) {
    metrics.RecordRequest(method, grpc::StatusCode::OK, 0.01);
    metrics.RecordRequest(method, grpc::StatusCode::RESOURCE_EXHAUSTED, 0.0001);
  }
  for (const char* tier : {"memory", "sqlite", "redis"}) metrics.CacheTier(tier).hits += 1;
  for (auto _ : state) {
    std::string text = metrics.RenderPrometheusText();
    benchmark::DoNotOptimize(text);
  }
}
BENCHMARK(BM_RenderPrometheusText);

}  // namespace

BENCHMARK_MAIN();
