#include "src/metrics_http.h"

#include <httplib.h>
#include <sys/socket.h>

#include <charconv>
#include <chrono>
#include <utility>

#include "src/metrics.h"

namespace gearrattle::server {
namespace {

// A scrape is one small GET every few seconds: two threads are plenty, and a stuck
// scraper cannot hold more than these.
constexpr std::size_t kHttpThreads = 2;
constexpr time_t kIoTimeoutS = 5;
// How long Start waits for the listener thread to accept, which makes a later stop()
// certain to reach it (httplib ignores a stop that comes before its accept loop).
constexpr auto kStartTimeout = std::chrono::seconds(5);

// The exposition format's own media type (Prometheus text format 0.0.4).
constexpr const char* kContentType = "text/plain; version=0.0.4; charset=utf-8";
constexpr const char* kDefaultHost = "127.0.0.1";

struct HostPort {
  std::string host;
  int port = -1;
};

// false, with *error, when `address` is not [HOST:]PORT or [IPV6]:PORT.
bool ParseAddress(const std::string& address, HostPort* out, std::string* error) {
  std::string host;
  std::string port_text;
  if (address.starts_with("[")) {
    const std::size_t close = address.find(']');
    if (close == std::string::npos || close + 1 >= address.size() || address[close + 1] != ':') {
      *error = "\"" + address + "\": an IPv6 address must be written [ADDRESS]:PORT";
      return false;
    }
    host = address.substr(1, close - 1);
    port_text = address.substr(close + 2);
  } else if (const std::size_t colon = address.rfind(':'); colon != std::string::npos) {
    host = address.substr(0, colon);
    port_text = address.substr(colon + 1);
  } else {
    port_text = address;
  }
  if (host.empty()) host = kDefaultHost;
  int port = -1;
  const char* end = port_text.data() + port_text.size();
  const auto [last, status] = std::from_chars(port_text.data(), end, port);
  if (port_text.empty() || status != std::errc() || last != end || port < 0 || port > 65535) {
    *error = "\"" + address + "\": the port must be a whole number in [0, 65535]";
    return false;
  }
  out->host = host;
  out->port = port;
  return true;
}

std::string Url(const std::string& host, int port) {
  const bool ipv6 = host.find(':') != std::string::npos;
  return "http://" + (ipv6 ? "[" + host + "]" : host) + ":" + std::to_string(port) + "/metrics";
}

}  // namespace

std::string MetricsHttpServer::CheckAddress(const std::string& address) {
  HostPort where;
  std::string error;
  return ParseAddress(address, &where, &error) ? std::string() : error;
}

std::unique_ptr<MetricsHttpServer> MetricsHttpServer::Start(const std::string& address,
                                                            const ServerMetrics* metrics,
                                                            std::string* error) {
  HostPort where;
  if (!ParseAddress(address, &where, error)) return nullptr;

  auto http = std::make_unique<httplib::Server>();
  http->new_task_queue = [] { return new httplib::ThreadPool(kHttpThreads); };
  // SO_REUSEADDR only: a restart may bind while old connections sit in TIME_WAIT.
  // httplib's default also sets SO_REUSEPORT, which would let a second server bind the
  // same port and answer half of the scrapes in its stead.
  http->set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  http->set_read_timeout(kIoTimeoutS);
  http->set_write_timeout(kIoTimeoutS);
  http->Get("/metrics", [metrics](const httplib::Request&, httplib::Response& response) {
    response.set_content(metrics->RenderPrometheusText(), kContentType);
  });

  int port = where.port;
  if (port == 0) {
    port = http->bind_to_any_port(where.host);
  } else if (!http->bind_to_port(where.host, port)) {
    port = -1;
  }
  if (port <= 0) {
    *error = "cannot listen on " + address + " (address in use, or not an address of "
             "this host)";
    return nullptr;
  }
  std::unique_ptr<MetricsHttpServer> server(
      new MetricsHttpServer(std::move(http), Url(where.host, port)));
  const auto deadline = std::chrono::steady_clock::now() + kStartTimeout;
  while (!server->http_->is_running() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!server->http_->is_running()) {
    *error = "the HTTP listener on " + address + " did not start";
    return nullptr;  // the destructor joins the thread, which has ended
  }
  return server;
}

MetricsHttpServer::MetricsHttpServer(std::unique_ptr<httplib::Server> http, std::string url)
    : http_(std::move(http)), url_(std::move(url)) {
  listener_ = std::thread([this] { http_->listen_after_bind(); });
}

MetricsHttpServer::~MetricsHttpServer() {
  http_->stop();
  if (listener_.joinable()) listener_.join();
}

}  // namespace gearrattle::server
