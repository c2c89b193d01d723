// ArenaMessageAllocator: what gRPC asks of a message allocator for a callback unary
// method (server/src/arena_allocator.h); the SteadyState tests of service_test.cc run
// every call through it end to end.
#include <gtest/gtest.h>

#include "gearrattle/v1/gearrattle.pb.h"
#include "src/arena_allocator.h"

namespace gearrattle::server {
namespace {

using SteadyAllocator = ArenaMessageAllocator<v1::SteadyStateRequest, v1::SteadyStateResponse>;

TEST(ArenaMessageAllocator, GivesEachCallARequestAndAResponseOnOneArenaOfItsOwn) {
  SteadyAllocator allocator;
  grpc::MessageHolder<v1::SteadyStateRequest, v1::SteadyStateResponse>* first =
      allocator.AllocateMessages();
  grpc::MessageHolder<v1::SteadyStateRequest, v1::SteadyStateResponse>* second =
      allocator.AllocateMessages();
  ASSERT_NE(first->request()->GetArena(), nullptr);
  EXPECT_EQ(first->request()->GetArena(), first->response()->GetArena());
  EXPECT_NE(first->response()->GetArena(), second->response()->GetArena());
  first->Release();
  second->Release();
}

TEST(ArenaMessageAllocator, AResponseOnTheArenaHoldsWhatIsParsedIntoIt) {
  // A response as a cached answer fills it: envelopes parsed from bytes.
  v1::SteadyStateResponse original;
  for (int i = 0; i < 500; ++i) {
    v1::Extremum* e = original.mutable_orbit()->add_x_envelope();
    e->set_t_s(1e-4 * i);
    e->set_value(1e-6 * i);
  }
  const std::string bytes = original.SerializeAsString();

  SteadyAllocator allocator;
  auto* holder = allocator.AllocateMessages();
  ASSERT_TRUE(holder->response()->ParseFromString(bytes));
  EXPECT_EQ(holder->response()->SerializeAsString(), bytes);  // bit for bit
  holder->Release();
}

}  // namespace
}  // namespace gearrattle::server
