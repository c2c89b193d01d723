// The Prometheus exposition (src/metrics.h) and the hooks that feed it: the cache tiers
// and the worker pool. The scrape over HTTP is tested end to end in tests/deploy.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "cache/memory_lru.h"
#include "cache/tiered_cache.h"
#include "src/metrics.h"
#include "src/worker_pool.h"

namespace gearrattle::server {
namespace {

bool HasLine(const std::string& text, const std::string& line) {
  return text.starts_with(line + "\n") || text.find("\n" + line + "\n") != std::string::npos;
}

TEST(ServerMetrics, CountsRequestsByMethodAndStatusCode) {
  ServerMetrics metrics;
  metrics.RecordRequest("SteadyState", grpc::StatusCode::OK, 0.002);
  metrics.RecordRequest("SteadyState", grpc::StatusCode::OK, 0.003);
  metrics.RecordRequest("SteadyState", grpc::StatusCode::INVALID_ARGUMENT, 0.0001);
  metrics.RecordRequest("Describe", grpc::StatusCode::OK, 0.0001);
  const std::string text = metrics.RenderPrometheusText();
  EXPECT_TRUE(HasLine(text, R"(gearrattle_requests_total{method="SteadyState",code="OK"} 2)"))
      << text;
  EXPECT_TRUE(HasLine(
      text, R"(gearrattle_requests_total{method="SteadyState",code="INVALID_ARGUMENT"} 1)"));
  EXPECT_TRUE(HasLine(text, R"(gearrattle_requests_total{method="Describe",code="OK"} 1)"));
  // Codes never seen are left out rather than listed as zeros.
  EXPECT_EQ(text.find(R"(method="Describe",code="INVALID_ARGUMENT")"), std::string::npos);
}

TEST(ServerMetrics, CountsAnUndefinedStatusCodeAsUnknown) {  // gRPC defines 0 .. 16
  ServerMetrics metrics;
  metrics.RecordRequest("Simulate", static_cast<grpc::StatusCode>(20), 0.1);
  EXPECT_TRUE(HasLine(metrics.RenderPrometheusText(),
                      R"(gearrattle_requests_total{method="Simulate",code="UNKNOWN"} 1)"));
}

TEST(ServerMetrics, PutsALatencyOnABucketBoundIntoThatBucket) {
  ServerMetrics metrics;
  metrics.RecordRequest("Sweep", grpc::StatusCode::OK, 0.001);  // exactly le="0.001"
  const std::string text = metrics.RenderPrometheusText();
  EXPECT_TRUE(
      HasLine(text, R"(gearrattle_request_duration_seconds_bucket{method="Sweep",le="0.0005"} 0)"))
      << text;
  EXPECT_TRUE(
      HasLine(text, R"(gearrattle_request_duration_seconds_bucket{method="Sweep",le="0.001"} 1)"));
}

TEST(ServerMetrics, RendersCumulativeBucketsEndingInTheCountAndTheSum) {
  ServerMetrics metrics;
  metrics.RecordRequest("Simulate", grpc::StatusCode::OK, 0.02);
  metrics.RecordRequest("Simulate", grpc::StatusCode::CANCELLED, 0.7);
  metrics.RecordRequest("Simulate", grpc::StatusCode::OK, 1000.0);  // beyond the last bound
  const std::string text = metrics.RenderPrometheusText();
  const std::string bucket = R"(gearrattle_request_duration_seconds_bucket{method="Simulate",le=)";
  EXPECT_TRUE(HasLine(text, bucket + R"("0.01"} 0)")) << text;
  EXPECT_TRUE(HasLine(text, bucket + R"("0.025"} 1)"));
  EXPECT_TRUE(HasLine(text, bucket + R"("1"} 2)"));
  EXPECT_TRUE(HasLine(text, bucket + R"("300"} 2)"));
  EXPECT_TRUE(HasLine(text, bucket + R"("+Inf"} 3)"));
  EXPECT_TRUE(HasLine(text, R"(gearrattle_request_duration_seconds_count{method="Simulate"} 3)"));
  EXPECT_TRUE(HasLine(text, R"(gearrattle_request_duration_seconds_sum{method="Simulate"} 1000.72)"));
  EXPECT_TRUE(HasLine(text, "# TYPE gearrattle_request_duration_seconds histogram"));
}

TEST(ServerMetrics, EscapesQuotesAndBackslashesInLabelValues) {
  ServerMetrics metrics;
  metrics.CacheTier("a\"b\\c").hits.fetch_add(1);
  EXPECT_TRUE(HasLine(metrics.RenderPrometheusText(),
                      R"(gearrattle_cache_hits_total{tier="a\"b\\c"} 1)"));
}

TEST(ServerMetrics, CountsSteadyStatesBySourceListingEverySource) {
  ServerMetrics metrics;
  metrics.SteadyServed(ServerMetrics::SteadySource::kCache);
  metrics.SteadyServed(ServerMetrics::SteadySource::kCache);
  metrics.SteadyServed(ServerMetrics::SteadySource::kComputed);
  const std::string text = metrics.RenderPrometheusText();
  EXPECT_TRUE(HasLine(text, R"(gearrattle_steady_results_total{source="cache"} 2)")) << text;
  EXPECT_TRUE(HasLine(text, R"(gearrattle_steady_results_total{source="computed"} 1)"));
  // Listed at zero too, so that a ratio over the sources is defined from the start.
  EXPECT_TRUE(HasLine(text, R"(gearrattle_steady_results_total{source="shared"} 0)"));
}

TEST(NamedSlots, FoldsNamesBeyondItsCapacityIntoOther) {
  NamedSlots<CacheTierCounters, 3> slots;
  slots.Find("a").hits += 1;
  slots.Find("b").hits += 1;
  slots.Find("c").hits += 1;  // the last slot becomes "other"
  slots.Find("d").hits += 1;
  slots.Find("a").hits += 1;
  std::string seen;
  slots.ForEach([&](const std::string& name, const CacheTierCounters& counters) {
    seen += name + "=" + std::to_string(counters.hits.load()) + " ";
  });
  EXPECT_EQ(seen, "a=2 b=1 other=2 ");
}

TEST(NamedSlots, GivesOneSlotPerNameUnderConcurrentFirstUse) {
  NamedSlots<CacheTierCounters, 8> slots;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&slots] {
      for (int i = 0; i < 1000; ++i) slots.Find(i % 2 == 0 ? "even" : "odd").hits += 1;
    });
  }
  for (std::thread& thread : threads) thread.join();
  std::string seen;
  slots.ForEach([&](const std::string& name, const CacheTierCounters& counters) {
    seen += name + "=" + std::to_string(counters.hits.load()) + " ";
  });
  EXPECT_TRUE(seen == "even=2000 odd=2000 " || seen == "odd=2000 even=2000 ") << seen;
}

TEST(CacheTierName, IsTheLeadingWordOfTheBackendDescription) {
  EXPECT_EQ(CacheTierName("sqlite:/var/cache/gearrattle/steady.sqlite"), "sqlite");
  EXPECT_EQ(CacheTierName("redis://redis:6379 (ttl 3600 s)"), "redis");
  EXPECT_EQ(CacheTierName("memory(lru 1024)"), "memory");
  EXPECT_EQ(CacheTierName("(odd)"), "unknown");
}

// A persistent tier with a name of its own, so that its counts are told apart from the
// LRU's.
class NamedStore final : public CacheBackend {
 public:
  std::optional<std::string> Get(const std::string& key) override {
    if (key == stored_key_) return stored_value_;
    return std::nullopt;
  }
  void Put(const std::string& key, const std::string& value) override {
    stored_key_ = key;
    stored_value_ = value;
  }
  std::string Describe() const override { return "teststore:somewhere"; }

 private:
  std::string stored_key_;
  std::string stored_value_;
};

struct TierSnapshot {
  std::uint64_t hits;
  std::uint64_t misses;
};

TierSnapshot Snapshot(ServerMetrics& metrics, const char* tier) {
  CacheTierCounters& counters = metrics.CacheTier(tier);
  return {counters.hits.load(), counters.misses.load()};
}

TEST(TieredCacheMetrics, CountsEachTierThatALookupReaches) {
  auto store = std::make_unique<NamedStore>();
  store->Put("warm", "value");  // present in the persistent tier only
  ServerMetrics metrics;  // the cache counts in the metrics it is given, no global
  TieredCache cache(4, std::move(store), &metrics);
  const TierSnapshot memory_before = Snapshot(metrics, "memory");
  const TierSnapshot store_before = Snapshot(metrics, "teststore");

  EXPECT_FALSE(cache.Get("cold").has_value());  // memory miss, store miss
  EXPECT_TRUE(cache.Get("warm").has_value());   // memory miss, store hit (copied to the LRU)
  EXPECT_TRUE(cache.Get("warm").has_value());   // memory hit, store not asked

  const TierSnapshot memory_after = Snapshot(metrics, "memory");
  const TierSnapshot store_after = Snapshot(metrics, "teststore");
  EXPECT_EQ(memory_after.hits - memory_before.hits, 1u);
  EXPECT_EQ(memory_after.misses - memory_before.misses, 2u);
  EXPECT_EQ(store_after.hits - store_before.hits, 1u);
  EXPECT_EQ(store_after.misses - store_before.misses, 1u);
}

TEST(WorkerPoolMetrics, ReportsRunningAndQueuedJobsAndReturnsToZero) {
  ServerMetrics metrics;
  const std::int64_t queued_before = metrics.jobs_queued();
  const std::int64_t running_before = metrics.jobs_in_flight();
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::promise<void> started;
  {
    WorkerPool pool(1, 4, &metrics);
    ASSERT_TRUE(pool.TrySubmit([&] {
      started.set_value();
      released.wait();
    }));
    started.get_future().wait();
    ASSERT_TRUE(pool.TrySubmit([released] { released.wait(); }));  // waits for the thread
    EXPECT_EQ(metrics.jobs_in_flight() - running_before, 1);
    EXPECT_EQ(metrics.jobs_queued() - queued_before, 1);
    release.set_value();
  }  // the destructor runs both tasks before it joins
  EXPECT_EQ(metrics.jobs_in_flight(), running_before);
  EXPECT_EQ(metrics.jobs_queued(), queued_before);
}

}  // namespace
}  // namespace gearrattle::server
