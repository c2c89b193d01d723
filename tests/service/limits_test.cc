// Server limits: each bounds the work or memory of one request.
#include <gtest/gtest.h>

#include <functional>

#include "gearrattle/model.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "src/limits.h"
#include "src/status.h"

namespace gearrattle::server {
namespace {

core::Model ModelAt(double frequency_hz) {
  core::LoadingSpec loading;
  loading.frequency_hz = frequency_hz;
  return core::ResolveModel(core::GearPairSpec{}, loading, core::DampingLaw::kNonlinear).model;
}

bool IsLimit(const std::function<void()>& check) {
  try {
    check();
  } catch (const ServiceError& error) {
    return error.kind() == ServiceError::Kind::kLimit;
  }
  return false;
}

// Seconds alone do not bound the work: at 1 MHz, 10 s is 10^7 forcing periods.
TEST(ServiceLimits, BoundTheForcingPeriodsOfASimulationNotOnlyItsSeconds) {
  const ServiceLimits limits;
  core::SimulationOptions options;
  options.t_end_s = 10.0;  // well under max_simulated_time_s
  EXPECT_FALSE(IsLimit([&] { CheckSimulationLimits(ModelAt(20.0), options, 0, limits); }));
  EXPECT_TRUE(IsLimit([&] { CheckSimulationLimits(ModelAt(1e6), options, 0, limits); }));
}

TEST(ServiceLimits, BoundTheSamplesOfASteadyOrbit) {
  const ServiceLimits limits;
  core::SteadyStateOptions options;
  options.samples_per_period = 8192;  // allowed alone
  options.max_multiplicity = 4;
  EXPECT_FALSE(IsLimit([&] { CheckSteadyLimits(options, limits); }));
  options.max_multiplicity = 64;  // 524289 samples: ~25 MB in one message
  EXPECT_TRUE(IsLimit([&] { CheckSteadyLimits(options, limits); }));
}

// A client splitting its work needs to know which field to shrink, as for bad input.
TEST(ServiceLimits, ReachTheClientAsResourceExhaustedWithABadRequestNamingTheField) {
  const ServiceLimits limits;
  core::SteadyStateOptions options;
  options.max_periods = limits.max_periods + 1;
  grpc::Status status;
  try {
    CheckSteadyLimits(options, limits);
  } catch (const ServiceError&) {
    status = ToGrpcStatus(std::current_exception());
  }
  ASSERT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  google::rpc::Status details;
  ASSERT_TRUE(details.ParseFromString(status.error_details()));
  ASSERT_EQ(details.details_size(), 1);
  google::rpc::BadRequest bad_request;
  ASSERT_TRUE(details.details(0).UnpackTo(&bad_request));
  ASSERT_EQ(bad_request.field_violations_size(), 1);
  EXPECT_EQ(bad_request.field_violations(0).field(), "options.max_periods");
  EXPECT_NE(bad_request.field_violations(0).description().find("at most 1000000"),
            std::string::npos);
}

TEST(ServiceLimits, MeetTheIssuesFloors) {
  const ServiceLimits limits;
  EXPECT_GE(limits.max_samples_per_simulation, 100'000'000u);
  EXPECT_GE(limits.max_sweep_points, 100'000u);
}

}  // namespace
}  // namespace gearrattle::server
