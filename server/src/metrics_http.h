// The /metrics endpoint: cpp-httplib (Debian's libcpp-httplib) serving
// ServerMetrics::RenderPrometheusText() on its own two threads, apart from gRPC.
#pragma once

#include <memory>
#include <string>
#include <thread>

namespace httplib {
class Server;
}

namespace gearrattle::server {

class ServerMetrics;

class MetricsHttpServer {
 public:
  // Listens on `address`: "HOST:PORT", "[IPV6]:PORT", or a bare "PORT", which means
  // 127.0.0.1 (the metrics are not meant for the world unless one says so). Port 0
  // picks a free one. nullptr, with *error saying why, when it cannot listen.
  // `metrics` (not owned, not null) must outlive the server.
  static std::unique_ptr<MetricsHttpServer> Start(const std::string& address,
                                                   const ServerMetrics* metrics,
                                                   std::string* error);
  // Empty when `address` has one of the forms Start accepts, else what is wrong with it
  // (for validating the flag before anything starts).
  static std::string CheckAddress(const std::string& address);

  ~MetricsHttpServer();  // stops listening and joins its threads
  MetricsHttpServer(const MetricsHttpServer&) = delete;
  MetricsHttpServer& operator=(const MetricsHttpServer&) = delete;

  // "http://HOST:PORT/metrics" with the port actually bound.
  const std::string& url() const { return url_; }

 private:
  MetricsHttpServer(std::unique_ptr<httplib::Server> http, std::string url);

  std::unique_ptr<httplib::Server> http_;
  std::string url_;
  std::thread listener_;
};

}  // namespace gearrattle::server
