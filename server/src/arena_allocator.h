// The request and response of a unary callback call on one protobuf arena per call.
//
// A cached SteadyState answer parses the envelopes and events out of the cached value:
// hundreds of small Extremum messages, each a malloc and a free on the heap (the
// largest item of the service's CPU per cached request after gRPC itself, see
// docs/performance.md, "Service"). On an arena they are bump allocations released at
// once when gRPC is done with the call.
#pragma once

#include <google/protobuf/arena.h>
#include <grpcpp/support/message_allocator.h>

namespace gearrattle::server {

template <typename Request, typename Response>
class ArenaMessageAllocator final : public grpc::MessageAllocator<Request, Response> {
 public:
  grpc::MessageHolder<Request, Response>* AllocateMessages() override { return new Holder; }

 private:
  class Holder final : public grpc::MessageHolder<Request, Response> {
   public:
    Holder() {
      this->set_request(google::protobuf::Arena::CreateMessage<Request>(&arena_));
      this->set_response(google::protobuf::Arena::CreateMessage<Response>(&arena_));
    }
    // gRPC calls this once the call is over: the messages go with the arena.
    void Release() override { delete this; }

   private:
    google::protobuf::Arena arena_;
  };
};

}  // namespace gearrattle::server
