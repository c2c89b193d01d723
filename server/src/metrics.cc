#include "src/metrics.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "support/status_code_name.h"

namespace gearrattle::server {
namespace {

std::size_t CodeIndex(grpc::StatusCode code) {
  const int value = static_cast<int>(code);
  if (value < 0 || value >= static_cast<int>(kStatusCodes)) {
    return static_cast<std::size_t>(grpc::StatusCode::UNKNOWN);
  }
  return static_cast<std::size_t>(value);
}

std::size_t BucketIndex(double seconds) {
  // First bound >= seconds: Prometheus buckets are "less than or equal".
  const auto bound = std::lower_bound(kLatencyBucketsS.begin(), kLatencyBucketsS.end(), seconds);
  return static_cast<std::size_t>(bound - kLatencyBucketsS.begin());
}

// Label values: backslash, double quote and newline escaped, as the format requires.
std::string EscapeLabel(std::string_view value) {
  std::string out;
  out.reserve(value.size());
  for (const char c : value) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '"') {
      out += "\\\"";
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

// Shortest fixed-point text that reads back as the same double ("0.0005", "300", "2.5"):
// le labels must spell a bound identically in every scrape.
std::string FormatBound(double value) {
  char text[64];
  const auto result = std::to_chars(text, text + sizeof text, value, std::chars_format::fixed);
  return std::string(text, result.ptr);
}

void Header(std::string* out, std::string_view name, std::string_view type,
            std::string_view help) {
  out->append("# HELP ").append(name).append(" ").append(help).append("\n");
  out->append("# TYPE ").append(name).append(" ").append(type).append("\n");
}

template <typename Number>
void Sample(std::string* out, std::string_view name, std::string_view labels, Number value) {
  out->append(name);
  if (!labels.empty()) out->append("{").append(labels).append("}");
  out->append(" ").append(std::to_string(value)).append("\n");
}

std::string Label(std::string_view key, std::string_view value) {
  return std::string(key) + "=\"" + EscapeLabel(value) + "\"";
}

}  // namespace

void ServerMetrics::RecordRequest(std::string_view method, grpc::StatusCode code,
                                  double seconds) {
  MethodCounters& counters = methods_.Find(method);
  counters.by_code[CodeIndex(code)].fetch_add(1, std::memory_order_relaxed);
  counters.latency_buckets[BucketIndex(seconds)].fetch_add(1, std::memory_order_relaxed);
  const double nanoseconds = std::max(0.0, seconds) * 1e9;
  counters.latency_sum_ns.fetch_add(static_cast<std::uint64_t>(std::llround(nanoseconds)),
                                    std::memory_order_relaxed);
}

std::string ServerMetrics::RenderPrometheusText() const {
  std::string out;

  Header(&out, "gearrattle_requests_total", "counter",
         "RPCs finished, by method and gRPC status code.");
  methods_.ForEach([&](const std::string& method, const MethodCounters& counters) {
    for (std::size_t code = 0; code < kStatusCodes; ++code) {
      const std::uint64_t count = counters.by_code[code].load(std::memory_order_relaxed);
      if (count == 0) continue;  // 17 codes x methods of zeros would only add noise
      const std::string name = rpc::StatusCodeName(static_cast<grpc::StatusCode>(code));
      Sample(&out, "gearrattle_requests_total",
             Label("method", method) + "," + Label("code", name), count);
    }
  });

  Header(&out, "gearrattle_request_duration_seconds", "histogram",
         "Wall time from the start of an RPC to its final status, by method.");
  methods_.ForEach([&](const std::string& method, const MethodCounters& counters) {
    const std::string method_label = Label("method", method);
    std::uint64_t cumulative = 0;
    for (std::size_t i = 0; i < counters.latency_buckets.size(); ++i) {
      cumulative += counters.latency_buckets[i].load(std::memory_order_relaxed);
      const std::string bound = i < kLatencyBucketsS.size() ? FormatBound(kLatencyBucketsS[i])
                                                            : std::string("+Inf");
      Sample(&out, "gearrattle_request_duration_seconds_bucket",
             method_label + "," + Label("le", bound), cumulative);
    }
    const double sum_s =
        static_cast<double>(counters.latency_sum_ns.load(std::memory_order_relaxed)) * 1e-9;
    out.append("gearrattle_request_duration_seconds_sum{").append(method_label).append("} ");
    char text[40];
    std::snprintf(text, sizeof text, "%.9g\n", sum_s);
    out.append(text);
    Sample(&out, "gearrattle_request_duration_seconds_count", method_label, cumulative);
  });

  Header(&out, "gearrattle_cache_hits_total", "counter",
         "Steady-state cache lookups answered by a tier, by tier.");
  tiers_.ForEach([&](const std::string& tier, const CacheTierCounters& counters) {
    Sample(&out, "gearrattle_cache_hits_total", Label("tier", tier),
           counters.hits.load(std::memory_order_relaxed));
  });
  Header(&out, "gearrattle_cache_misses_total", "counter",
         "Steady-state cache lookups a tier could not answer, by tier (a memory miss "
         "goes on to the next tier; a computed result looks twice, before and after "
         "joining its single flight).");
  tiers_.ForEach([&](const std::string& tier, const CacheTierCounters& counters) {
    Sample(&out, "gearrattle_cache_misses_total", Label("tier", tier),
           counters.misses.load(std::memory_order_relaxed));
  });

  Header(&out, "gearrattle_steady_results_total", "counter",
         "Steady states served (SteadyState calls and sweep points), by where the result "
         "came from: cache, computed, or shared (a concurrent identical computation).");
  constexpr std::array<const char*, 3> kSources = {"cache", "computed", "shared"};
  for (std::size_t i = 0; i < kSources.size(); ++i) {
    Sample(&out, "gearrattle_steady_results_total", Label("source", kSources[i]),
           steady_served_[i].load(std::memory_order_relaxed));
  }

  Header(&out, "gearrattle_jobs_queued", "gauge",
         "Jobs accepted by the worker pool and waiting for a thread.");
  Sample(&out, "gearrattle_jobs_queued", "", jobs_queued());
  Header(&out, "gearrattle_jobs_in_flight", "gauge", "Jobs running on worker pool threads.");
  Sample(&out, "gearrattle_jobs_in_flight", "", jobs_in_flight());

  Header(&out, "gearrattle_samples_streamed_total", "counter",
         "Simulate samples handed to gRPC for sending.");
  Sample(&out, "gearrattle_samples_streamed_total", "", samples_streamed());
  return out;
}



}  // namespace gearrattle::server
