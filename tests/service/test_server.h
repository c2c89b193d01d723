// The in-process server of the service tests: a real server on 127.0.0.1 (TCP, so that
// HTTP/2 flow control and deadlines behave as in production), its own in-memory cache,
// and the generated stub; plus the reading of a status's BadRequest details.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "cache/cache.h"
#include "gearrattle/v1/gearrattle.grpc.pb.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "src/service.h"

namespace gearrattle::server {

// A server with its own cache and service, listening on an ephemeral port.
class TestServer {
 public:
  explicit TestServer(ServiceConfig config = DefaultConfig())
      : cache_(MakeCacheBackend("memory", 256)) {
    config.cache = cache_.get();
    service_ = std::make_unique<GearRattleService>(config);
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(service_.get());
    server_ = builder.BuildAndStart();
    EXPECT_NE(port, 0);
    address_ = "127.0.0.1:" + std::to_string(port);
    channel_ = grpc::CreateChannel(address_, grpc::InsecureChannelCredentials());
    stub_ = v1::GearRattle::NewStub(channel_);
  }

  ~TestServer() {
    // Calls still running (a failed test) are cancelled; then the pool joins.
    service_->CancelAll();
    server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  }

  static ServiceConfig DefaultConfig() {
    ServiceConfig config;
    config.workers = 2;
    config.queue_capacity = 8;
    config.cache_salt = "test";
    return config;
  }

  v1::GearRattle::Stub& stub() { return *stub_; }

  // A stub on a channel (a connection) of its own, with `args`.
  std::unique_ptr<v1::GearRattle::Stub> NewStub(const grpc::ChannelArguments& args) const {
    return v1::GearRattle::NewStub(
        grpc::CreateCustomChannel(address_, grpc::InsecureChannelCredentials(), args));
  }
  GearRattleService& service() { return *service_; }

  // True once no call is in flight on the server, i.e. every computation has stopped
  // (a call ends only after its worker has returned).
  bool WaitUntilIdle(std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    return service_->WaitUntilIdle(timeout);
  }

 private:
  std::unique_ptr<CacheBackend> cache_;
  std::unique_ptr<GearRattleService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::string address_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::GearRattle::Stub> stub_;
};


// The fields of the BadRequest packed in the status's binary details.
inline std::vector<std::string> BadRequestFields(const grpc::Status& status) {
  google::rpc::Status details;
  EXPECT_TRUE(details.ParseFromString(status.error_details()));
  EXPECT_EQ(details.code(), static_cast<int>(status.error_code()));
  std::vector<std::string> fields;
  for (const google::protobuf::Any& any : details.details()) {
    google::rpc::BadRequest bad_request;
    if (!any.UnpackTo(&bad_request)) continue;
    for (const auto& violation : bad_request.field_violations()) {
      EXPECT_FALSE(violation.description().empty());
      fields.push_back(violation.field());
    }
  }
  return fields;
}

}  // namespace gearrattle::server
