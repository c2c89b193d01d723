// One spdlog info line per request, written when the call finishes:
//   rpc=SteadyState key=3fa4... cache=hit ms=0.8 status=OK
// Write() also counts the request, its status and latency in the service's metrics.
#pragma once

#include <chrono>
#include <string>
#include <string_view>
#include <utility>

#include <grpcpp/support/status.h>

namespace gearrattle::server {

class ServerMetrics;

class RequestLog {
 public:
  RequestLog(std::string_view method, ServerMetrics* metrics)
      : method_(method), metrics_(metrics), started_(std::chrono::steady_clock::now()) {}

  void set_cache_key(std::string key) { cache_key_ = std::move(key); }
  // "hit", "miss", or for a sweep "H/N" (H hits among N points) ("-" when the call used no cache).
  void set_cache(std::string cache) { cache_ = std::move(cache); }
  // Extra context, e.g. "samples=4096".
  void set_detail(std::string detail) { detail_ = std::move(detail); }

  void Write(const grpc::Status& status) const;

 private:
  std::string method_;
  ServerMetrics* metrics_;
  std::chrono::steady_clock::time_point started_;
  std::string cache_key_ = "-";
  std::string cache_ = "-";
  std::string detail_;
};


}  // namespace gearrattle::server
