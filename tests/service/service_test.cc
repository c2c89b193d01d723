// The gRPC service end to end, in process: a real server on 127.0.0.1 (TCP, so that
// HTTP/2 flow control and deadlines behave as in production) and the generated stub.
#include "src/service.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <future>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "cache/cache.h"
#include "cache/cache_key.h"
#include "gearrattle/simulate.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/sweep.h"
#include "gearrattle/v1/gearrattle.grpc.pb.h"
#include "gearrattle/version.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "service/test_server.h"

namespace gearrattle::server {
namespace {

using ::testing::Contains;
using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A long simulation: 5000 s of the default model with 5 * 10^7 samples, a minute or so of
// work; the cancellation tests stop it after a few chunks.
v1::SimulateRequest LongSimulation() {
  v1::SimulateRequest request;
  request.set_t_end_s(5000.0);
  request.set_sample_dt_s(1e-4);
  return request;
}

struct SimulateStream {
  grpc::Status status;
  std::vector<v1::SimulateResponse> messages;
};

SimulateStream RunSimulate(v1::GearRattle::Stub& stub, const v1::SimulateRequest& request) {
  grpc::ClientContext context;
  SimulateStream out;
  auto reader = stub.Simulate(&context, request);
  v1::SimulateResponse response;
  while (reader->Read(&response)) out.messages.push_back(response);
  out.status = reader->Finish();
  return out;
}

struct SweepStream {
  grpc::Status status;
  std::vector<v1::SweepPoint> points;
};

SweepStream RunSweepCall(v1::GearRattle::Stub& stub, const v1::SweepRequest& request) {
  grpc::ClientContext context;
  SweepStream out;
  auto reader = stub.Sweep(&context, request);
  v1::SweepPoint point;
  while (reader->Read(&point)) out.points.push_back(point);
  out.status = reader->Finish();
  return out;
}

grpc::Status CallSteadyState(v1::GearRattle::Stub& stub, const v1::SteadyStateRequest& request,
                             v1::SteadyStateResponse* response) {
  grpc::ClientContext context;
  return stub.SteadyState(&context, request, response);
}

bool BitEqual(const google::protobuf::RepeatedField<double>& a, const std::vector<double>& b) {
  return static_cast<std::size_t>(a.size()) == b.size() &&
         (b.empty() || std::memcmp(a.data(), b.data(), b.size() * sizeof(double)) == 0);
}

std::size_t ResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
}

core::Model DefaultCoreModel() {
  core::LoadingSpec loading;
  loading.load_ratio = core::kDefaultLoadRatio;
  return core::ResolveModel(core::GearPairSpec{}, loading, core::DampingLaw::kNonlinear).model;
}

// ---------------------------------------------------------------------------------
// Simulate

TEST(SimulateRpc, StreamsEverySampleInOrderAndBitForBitAsCoreComputesIt) {
  TestServer server;
  v1::SimulateRequest request;
  request.set_t_end_s(0.5);
  request.set_sample_dt_s(1e-4);
  request.add_sample_times_s(5e-5);
  request.add_sample_times_s(0.12345);
  request.set_chunk_samples(1000);
  const SimulateStream stream = RunSimulate(server.stub(), request);
  ASSERT_TRUE(stream.status.ok()) << stream.status.error_message();
  ASSERT_GE(stream.messages.size(), 3u);

  // The same run straight through core.
  core::SimulationOptions options;
  options.t_end_s = 0.5;
  options.sample_dt_s = 1e-4;
  options.sample_times_s = {5e-5, 0.12345};
  core::CollectingSink expected;
  const core::Model model = DefaultCoreModel();
  const core::SimulationSummary expected_summary = core::Simulate(model, options, &expected);
  ASSERT_GT(expected.events.size(), 0u);  // the default model rattles

  ASSERT_TRUE(stream.messages.front().has_header());
  const v1::SimulateHeader& header = stream.messages.front().header();
  EXPECT_EQ(header.expected_samples(), expected.samples.size());
  EXPECT_EQ(header.cache_key(), SimulationCacheKey(model, options, "test"));
  EXPECT_EQ(header.model().mass_kg(), model.mass_kg);
  ASSERT_TRUE(stream.messages.back().has_summary());
  const v1::SimulateSummary& summary = stream.messages.back().summary();
  EXPECT_EQ(summary.outcome(), v1::RUN_OUTCOME_COMPLETED);
  EXPECT_EQ(summary.samples(), expected.samples.size());
  EXPECT_EQ(summary.events(), expected.events.size());
  EXPECT_EQ(summary.final_state().x_m(), expected_summary.final_state.x_m);

  v1::SampleColumns all;
  std::vector<v1::ContactEvent> events;
  for (std::size_t i = 1; i + 1 < stream.messages.size(); ++i) {
    ASSERT_TRUE(stream.messages[i].has_chunk()) << "message " << i;
    const v1::SimulateChunk& chunk = stream.messages[i].chunk();
    EXPECT_EQ(chunk.first_sample_index(), static_cast<std::uint64_t>(all.t_s_size()));
    EXPECT_LE(chunk.samples().t_s_size(), 1000);
    all.MergeFrom(chunk.samples());
    events.insert(events.end(), chunk.events().begin(), chunk.events().end());
  }
  EXPECT_TRUE(BitEqual(all.t_s(), expected.samples.t_s));
  EXPECT_TRUE(BitEqual(all.x_m(), expected.samples.x_m));
  EXPECT_TRUE(BitEqual(all.v_m_s(), expected.samples.v_m_s));
  EXPECT_TRUE(BitEqual(all.a_m_s2(), expected.samples.a_m_s2));
  EXPECT_TRUE(BitEqual(all.damping_force_n(), expected.samples.damping_force_n));
  EXPECT_TRUE(BitEqual(all.stiffness_force_n(), expected.samples.stiffness_force_n));
  ASSERT_EQ(static_cast<std::size_t>(all.region_size()), expected.samples.size());
  for (int i = 0; i < all.region_size(); ++i) {
    ASSERT_EQ(all.region(i), expected.samples.region[static_cast<std::size_t>(i)]) << i;
  }
  ASSERT_EQ(events.size(), expected.events.size());
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].t_s(), expected.events[i].t_s);
    EXPECT_EQ(events[i].v_m_s(), expected.events[i].v_m_s);
    EXPECT_EQ(events[i].enter(), expected.events[i].transition == core::ContactTransition::kEnter);
  }
}

TEST(SimulateRpc, SendsOnlyTheRequestedChannelsAndNoEventsWhenAskedTo) {
  TestServer server;
  v1::SimulateRequest request;
  request.set_t_end_s(0.2);
  request.set_sample_dt_s(1e-3);
  request.add_channels(v1::CHANNEL_X);
  request.add_channels(v1::CHANNEL_REGION);
  request.set_omit_events(true);
  const SimulateStream stream = RunSimulate(server.stub(), request);
  ASSERT_TRUE(stream.status.ok()) << stream.status.error_message();
  std::uint64_t samples = 0;
  for (const v1::SimulateResponse& message : stream.messages) {
    if (!message.has_chunk()) continue;
    const v1::SampleColumns& columns = message.chunk().samples();
    EXPECT_EQ(columns.x_m_size(), columns.t_s_size());
    EXPECT_EQ(columns.region_size(), columns.t_s_size());
    EXPECT_EQ(columns.v_m_s_size(), 0);
    EXPECT_EQ(columns.a_m_s2_size(), 0);
    EXPECT_EQ(columns.damping_force_n_size(), 0);
    EXPECT_EQ(columns.stiffness_force_n_size(), 0);
    EXPECT_EQ(message.chunk().events_size(), 0);
    samples += static_cast<std::uint64_t>(columns.t_s_size());
  }
  EXPECT_EQ(samples, 201u);
  EXPECT_EQ(stream.messages.back().summary().events(), 0u);
}

TEST(SimulateRpc, ClientCancellationStopsALongSimulationQuickly) {
  TestServer server;
  grpc::ClientContext context;
  auto reader = server.stub().Simulate(&context, LongSimulation());
  v1::SimulateResponse response;
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(reader->Read(&response));  // header and chunks

  const auto cancelled_at = Clock::now();
  context.TryCancel();
  while (reader->Read(&response)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  // The run would take a minute; the server's computation must have stopped.
  ASSERT_TRUE(server.WaitUntilIdle());
  const double stopped_ms =
      std::chrono::duration<double, std::milli>(Clock::now() - cancelled_at).count();
  RecordProperty("stopped_after_cancel_ms", std::to_string(stopped_ms));
  EXPECT_LT(stopped_ms, 5000.0);
}

TEST(SimulateRpc, ADeadlineStopsALongSimulation) {
  TestServer server;
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(300));
  const auto started = Clock::now();
  auto reader = server.stub().Simulate(&context, LongSimulation());
  v1::SimulateResponse response;
  while (reader->Read(&response)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  ASSERT_TRUE(server.WaitUntilIdle());
  const double stopped_ms =
      std::chrono::duration<double, std::milli>(Clock::now() - started).count();
  RecordProperty("stopped_after_start_ms", std::to_string(stopped_ms));
  EXPECT_LT(stopped_ms, 5000.0);
}

TEST(SimulateRpc, ASlowClientHoldsTheSolverBackInsteadOfBufferingItsOutput) {
  TestServer server;
  grpc::ClientContext context;
  auto reader = server.stub().Simulate(&context, LongSimulation());
  v1::SimulateResponse response;
  ASSERT_TRUE(reader->Read(&response));
  ASSERT_TRUE(reader->Read(&response));
  const std::size_t before = ResidentBytes();
  // Unthrottled, the solver would produce about 2 * 10^7 samples (1 GB of messages) in
  // this pause; throttled it waits after a couple of chunks plus the transport windows.
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const std::size_t after = ResidentBytes();
  EXPECT_LT(after, before + (200u << 20)) << "grew by " << static_cast<double>(after - before) / 1e6 << " MB";
  context.TryCancel();
  while (reader->Read(&response)) {
  }
  reader->Finish();
}

TEST(SimulateRpc, ANonPositiveEndTimeIsInvalidArgumentNamingT_end_s) {
  TestServer server;
  v1::SimulateRequest request;
  request.set_t_end_s(0.0);
  const SimulateStream stream = RunSimulate(server.stub(), request);
  EXPECT_EQ(stream.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(stream.status), Contains("t_end_s"));
  EXPECT_TRUE(stream.messages.empty());  // rejected before the header
}

TEST(SimulateRpc, RequestsOverTheLimitsAreResourceExhausted) {
  TestServer server;
  v1::SimulateRequest too_many_samples;
  too_many_samples.set_t_end_s(100.0);
  too_many_samples.set_sample_dt_s(1e-7);  // 10^9 + 1 samples
  v1::SimulateRequest too_long;
  too_long.set_t_end_s(1e6);
  v1::SimulateRequest too_big_chunks;
  too_big_chunks.set_t_end_s(0.1);
  too_big_chunks.set_chunk_samples(1'000'000);
  for (const v1::SimulateRequest& request : {too_many_samples, too_long, too_big_chunks}) {
    const SimulateStream stream = RunSimulate(server.stub(), request);
    EXPECT_EQ(stream.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED)
        << request.ShortDebugString() << ": " << stream.status.error_message();
  }
}

TEST(SimulateRpc, TheSampleLimitAdmitsAHundredMillionSamples) {
  ServiceConfig config;
  EXPECT_GE(config.limits.max_samples_per_simulation, 100'000'000u);
  EXPECT_GE(config.limits.max_sweep_points, 100'000u);
}

// ---------------------------------------------------------------------------------
// SteadyState

TEST(SteadyStateRpc, AMissIsComputedAndTheSameRequestThenHitsTheSameKey) {
  TestServer server;
  v1::SteadyStateRequest request;
  request.mutable_options()->set_samples_per_period(256);
  v1::SteadyStateResponse first, second, with_orbit;
  ASSERT_TRUE(CallSteadyState(server.stub(), request, &first).ok());
  ASSERT_TRUE(CallSteadyState(server.stub(), request, &second).ok());
  request.set_include_orbit(true);
  ASSERT_TRUE(CallSteadyState(server.stub(), request, &with_orbit).ok());

  EXPECT_EQ(first.result().outcome(), v1::STEADY_OUTCOME_CONVERGED);
  EXPECT_FALSE(first.cache_hit());
  EXPECT_TRUE(second.cache_hit());
  EXPECT_TRUE(with_orbit.cache_hit());
  EXPECT_EQ(first.cache_key(), second.cache_key());
  EXPECT_EQ(first.cache_key(), with_orbit.cache_key());
  EXPECT_EQ(first.result().metrics().SerializeAsString(),
            second.result().metrics().SerializeAsString());
  EXPECT_EQ(first.orbit().samples().t_s_size(), 0);  // read from the value only when asked for
  EXPECT_GT(first.orbit().x_envelope_size(), 0);     // the orbit's shape always comes
  EXPECT_EQ(first.orbit().SerializeAsString(), second.orbit().SerializeAsString());
  EXPECT_EQ(with_orbit.orbit().samples().t_s_size(), first.result().multiplicity() * 256 + 1);
  EXPECT_EQ(first.model().mass_kg(), DefaultCoreModel().mass_kg);

  core::SteadyStateOptions options;
  options.samples_per_period = 256;
  const core::SteadyStateResult expected = core::SolveSteadyState(DefaultCoreModel(), options);
  EXPECT_EQ(first.cache_key(), SteadyStateCacheKey(DefaultCoreModel(), options, "test"));
  EXPECT_EQ(first.result().periods_to_converge(), expected.periods_to_converge);
  EXPECT_EQ(first.result().metrics().x_max_m(), expected.metrics.x_max_m);
  EXPECT_EQ(first.result().metrics().a_rms_m_s2(), expected.metrics.a_rms_m_s2);
  EXPECT_TRUE(BitEqual(with_orbit.orbit().samples().x_m(), expected.orbit.x_m));
}

// A result the cache holds in memory is answered on the gRPC thread: it waits for no
// worker. With the only worker busy on a long simulation, a repeated SteadyState comes
// back at once, a hit, while a new one waits for the worker until its deadline.
TEST(SteadyStateRpc, AResultHeldInMemoryIsAnsweredWhileEveryWorkerIsBusy) {
  ServiceConfig config = TestServer::DefaultConfig();
  config.workers = 1;
  TestServer server(config);
  v1::SteadyStateRequest request;
  request.mutable_options()->set_samples_per_period(256);
  v1::SteadyStateResponse first;
  ASSERT_TRUE(CallSteadyState(server.stub(), request, &first).ok());

  grpc::ClientContext busy;
  auto running = server.stub().Simulate(&busy, LongSimulation());
  v1::SimulateResponse response;
  ASSERT_TRUE(running->Read(&response));  // the worker runs it (about a minute)

  auto call_with_deadline = [&](const v1::SteadyStateRequest& r, v1::SteadyStateResponse* out,
                                std::chrono::milliseconds deadline) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + deadline);
    return server.stub().SteadyState(&context, r, out);
  };
  v1::SteadyStateResponse again;
  // 5 s: far more than a hit takes (microseconds), far less than the simulation.
  const grpc::Status hit = call_with_deadline(request, &again, std::chrono::seconds(5));
  EXPECT_TRUE(hit.ok()) << hit.error_message();
  EXPECT_TRUE(again.cache_hit());
  EXPECT_EQ(again.result().SerializeAsString(), first.result().SerializeAsString());
  v1::SteadyStateRequest other = request;
  other.mutable_model()->mutable_loading()->mutable_forces()->set_load_ratio(0.7);
  v1::SteadyStateResponse waited;
  EXPECT_EQ(call_with_deadline(other, &waited, std::chrono::milliseconds(300)).error_code(),
            grpc::StatusCode::DEADLINE_EXCEEDED);

  busy.TryCancel();
  while (running->Read(&response)) {
  }
  EXPECT_TRUE(server.WaitUntilIdle());
}

TEST(SteadyStateRpc, EachBadInputIsInvalidArgumentNamingItsField) {
  TestServer server;
  struct Case {
    std::string what;
    std::function<void(v1::SteadyStateRequest*)> mutate;
    std::string field;
  };
  const std::vector<Case> cases = {
      {"NaN module", [](auto* r) { r->mutable_model()->mutable_gear_pair()->set_module_mm(kNaN); },
       "model.gear_pair.module_mm"},
      {"negative stiffness",
       [](auto* r) { r->mutable_model()->mutable_gear_pair()->set_mesh_stiffness_n_per_m(-1.0); },
       "model.gear_pair.mesh_stiffness_n_per_m"},
      {"damping ratio 1",
       [](auto* r) { r->mutable_model()->mutable_gear_pair()->set_damping_ratio(1.0); },
       "model.gear_pair.damping_ratio"},
      {"zero frequency",
       [](auto* r) { r->mutable_model()->mutable_loading()->set_frequency_hz(0.0); },
       "model.loading.frequency_hz"},
      {"alpha 0",
       [](auto* r) { r->mutable_model()->mutable_loading()->mutable_forces()->set_load_ratio(0.0); },
       "model.loading.forces.load_ratio"},
      {"torques without a force amplitude",
       [](auto* r) {
         r->mutable_model()->mutable_loading()->mutable_torques()->set_driving_mean_nm(10.0);
       },
       "model.loading.torques"},
      {"NaN initial state",
       [](auto* r) { r->mutable_model()->mutable_initial_state()->set_x_m(kNaN); },
       "model.initial_state.x_m"},
      {"too few periods", [](auto* r) { r->mutable_options()->set_max_periods(1); },
       "options.max_periods"},
      {"unknown damping law",
       [](auto* r) { r->mutable_model()->set_damping(static_cast<v1::DampingLaw>(9)); },
       "model.damping"},
  };
  for (const Case& c : cases) {
    v1::SteadyStateRequest request;
    c.mutate(&request);
    v1::SteadyStateResponse response;
    const grpc::Status status = CallSteadyState(server.stub(), request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.what;
    EXPECT_THAT(BadRequestFields(status), Contains(c.field)) << c.what;
    EXPECT_THAT(status.error_message(), HasSubstr(c.field)) << c.what;
  }
}

TEST(SteadyStateRpc, OptionsOverTheLimitsAreResourceExhausted) {
  TestServer server;
  v1::SteadyStateRequest request;
  request.mutable_options()->set_max_periods(2'000'000);
  v1::SteadyStateResponse response;
  EXPECT_EQ(CallSteadyState(server.stub(), request, &response).error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  request.mutable_options()->set_max_periods(100);
  request.mutable_options()->set_samples_per_period(1'000'000);
  EXPECT_EQ(CallSteadyState(server.stub(), request, &response).error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
}

// Undamped and started off the orbit: it never repeats, so it runs for minutes (a
// million periods) unless cancelled.
v1::SteadyStateRequest LongSteadyState() {
  v1::SteadyStateRequest request;
  request.mutable_model()->mutable_gear_pair()->set_damping_ratio(0.0);
  request.mutable_model()->mutable_initial_state()->set_x_m(10e-6);
  request.mutable_options()->set_max_periods(1'000'000);
  request.mutable_options()->set_samples_per_period(64);
  return request;
}

// B joins A's computation of the same key. B's deadline must free B's worker at once
// (the only free one: the queue holds nothing), while A's computation goes on.
TEST(SteadyStateRpc, AJoinerWhoseDeadlinePassesFreesItsWorkerWhileTheOwnerComputesOn) {
  ServiceConfig config = TestServer::DefaultConfig();
  config.workers = 2;
  config.queue_capacity = 0;
  TestServer server(config);
  const v1::SteadyStateRequest long_request = LongSteadyState();

  grpc::ClientContext owner_context;
  owner_context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  v1::SteadyStateResponse owner_response;
  auto owner = std::async(std::launch::async, [&] {
    return server.stub().SteadyState(&owner_context, long_request, &owner_response);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // A computes

  grpc::ClientContext joiner_context;
  joiner_context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(500));
  v1::SteadyStateResponse joiner_response;
  EXPECT_EQ(server.stub().SteadyState(&joiner_context, long_request, &joiner_response)
                .error_code(),
            grpc::StatusCode::DEADLINE_EXCEEDED);

  // The client's deadline and the server's are separate timers, so allow a moment; a
  // joiner that waited for A would hold its worker for as long as A runs.
  const auto give_up = Clock::now() + std::chrono::seconds(2);
  grpc::Status other;
  v1::SteadyStateResponse other_response;
  do {
    other = CallSteadyState(server.stub(), v1::SteadyStateRequest{}, &other_response);
  } while (other.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED && Clock::now() < give_up &&
           (std::this_thread::sleep_for(std::chrono::milliseconds(20)), true));
  EXPECT_TRUE(other.ok()) << other.error_message();
  EXPECT_EQ(owner.wait_for(std::chrono::seconds(0)), std::future_status::timeout)
      << "A's computation stopped with B";

  owner_context.TryCancel();
  EXPECT_EQ(owner.get().error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_TRUE(server.WaitUntilIdle());
}

// ---------------------------------------------------------------------------------
// Sweep

v1::SweepRequest TwoDimensionalSweep() {
  v1::SweepRequest request;
  request.mutable_inner()->set_parameter(v1::SWEEP_PARAMETER_LOAD_RATIO);
  for (double alpha : {0.1, 0.3, 0.5, 0.8}) request.mutable_inner()->add_values(alpha);
  request.mutable_outer()->set_parameter(v1::SWEEP_PARAMETER_FREQUENCY_HZ);
  for (double f : {15.0, 20.0, 25.0}) request.mutable_outer()->add_values(f);
  request.mutable_options()->set_samples_per_period(64);
  return request;
}

// Built by hand, not by the conversion under test: the axes here are load ratio and
// frequency only.
core::SweepSpec CoreSweepSpec(const v1::SweepRequest& request) {
  core::SweepSpec spec;
  spec.inner = core::SweepAxis::List(
      core::SweepParameter::kLoadRatio,
      std::vector<double>(request.inner().values().begin(), request.inner().values().end()));
  if (request.outer().parameter() == v1::SWEEP_PARAMETER_FREQUENCY_HZ) {
    spec.outer = core::SweepAxis::List(
        core::SweepParameter::kFrequencyHz,
        std::vector<double>(request.outer().values().begin(), request.outer().values().end()));
  }
  spec.steady.samples_per_period = request.options().samples_per_period();
  spec.continuation = request.continuation() == v1::CONTINUATION_FORWARD
                          ? core::ContinuationDirection::kForward
                          : core::ContinuationDirection::kNone;
  return spec;
}

void ExpectSameAsCore(const SweepStream& stream, const v1::SweepRequest& request) {
  const core::SweepSummary expected = core::RunSweep(CoreSweepSpec(request));
  ASSERT_EQ(stream.points.size(), expected.points.size());
  for (const v1::SweepPoint& point : stream.points) {
    const core::SweepPoint& want = expected.points[point.index()];
    EXPECT_EQ(point.inner_index(), want.inner_index);
    EXPECT_EQ(point.outer_index(), want.outer_index);
    EXPECT_EQ(point.inner_value(), want.inner_value);
    EXPECT_EQ(point.outer_value(), want.outer_value);
    const v1::SteadyResult& result = point.result();
    EXPECT_EQ(result.periods_to_converge(), want.result.periods_to_converge);
    EXPECT_EQ(result.metrics().x_max_m(), want.result.metrics.x_max_m) << point.index();
    EXPECT_EQ(result.metrics().a_min_m_s2(), want.result.metrics.a_min_m_s2) << point.index();
    ASSERT_EQ(result.strobe_cycle_x_m_size(), static_cast<int>(want.result.poincare_points.size()));
    EXPECT_EQ(result.strobe_cycle_x_m(0), want.result.poincare_points[0].x_m);
  }
}

// The points of a stream of selected points against the same indices of core's sweep
// of the whole grid.
void ExpectSameAsCoreAt(const SweepStream& stream, const v1::SweepRequest& whole) {
  const core::SweepSummary expected = core::RunSweep(CoreSweepSpec(whole));
  for (const v1::SweepPoint& point : stream.points) {
    const core::SweepPoint& want = expected.points.at(point.index());
    EXPECT_EQ(point.inner_value(), want.inner_value);
    EXPECT_EQ(point.result().metrics().x_max_m(), want.result.metrics.x_max_m) << point.index();
  }
}

TEST(SweepRpc, ReturnsEveryPointOnceWithProgressAndCoreSweepResults) {
  TestServer server;
  const v1::SweepRequest request = TwoDimensionalSweep();
  const SweepStream stream = RunSweepCall(server.stub(), request);
  ASSERT_TRUE(stream.status.ok()) << stream.status.error_message();
  ASSERT_EQ(stream.points.size(), 12u);
  std::map<std::uint64_t, int> seen;
  for (std::size_t i = 0; i < stream.points.size(); ++i) {
    const v1::SweepPoint& point = stream.points[i];
    ++seen[point.index()];
    EXPECT_EQ(point.completed(), i + 1);
    EXPECT_EQ(point.total(), 12u);
    EXPECT_TRUE(point.has_result());
    EXPECT_EQ(point.index(), point.outer_index() * 4 + point.inner_index());
    EXPECT_EQ(point.cache_key().size(), 64u);
  }
  for (std::uint64_t index = 0; index < 12; ++index) EXPECT_EQ(seen[index], 1) << index;
  ExpectSameAsCore(stream, request);
}

TEST(SweepRpc, ContinuationGivesCoreContinuationResults) {
  TestServer server;
  v1::SweepRequest request;
  request.mutable_inner()->set_parameter(v1::SWEEP_PARAMETER_LOAD_RATIO);
  for (double alpha : {0.2, 0.4, 0.6, 0.8, 1.0}) request.mutable_inner()->add_values(alpha);
  request.mutable_options()->set_samples_per_period(64);
  request.set_continuation(v1::CONTINUATION_FORWARD);
  const SweepStream stream = RunSweepCall(server.stub(), request);
  ASSERT_TRUE(stream.status.ok()) << stream.status.error_message();
  ExpectSameAsCore(stream, request);
}

TEST(SweepRpc, ARepeatedSweepIsServedFromTheCache) {
  TestServer server;
  const v1::SweepRequest request = TwoDimensionalSweep();
  const SweepStream first = RunSweepCall(server.stub(), request);
  const SweepStream second = RunSweepCall(server.stub(), request);
  ASSERT_TRUE(second.status.ok());
  ASSERT_EQ(second.points.size(), 12u);
  for (const v1::SweepPoint& point : first.points) EXPECT_FALSE(point.cache_hit());
  for (const v1::SweepPoint& point : second.points) EXPECT_TRUE(point.cache_hit());
}

TEST(SweepRpc, AnUnknownParameterIsInvalidArgumentNamingTheAxis) {
  TestServer server;
  v1::SweepRequest request;
  request.mutable_inner()->set_parameter(static_cast<v1::SweepParameter>(99));
  request.mutable_inner()->add_values(1e8);
  const SweepStream stream = RunSweepCall(server.stub(), request);
  EXPECT_EQ(stream.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(stream.status), Contains("inner.parameter"));
}

TEST(SweepRpc, OptionsThatCoreRejectsAreInvalidArgumentNamingTheOption) {
  TestServer server;
  v1::SweepRequest request = TwoDimensionalSweep();
  request.mutable_options()->set_max_multiplicity(0);
  const SweepStream stream = RunSweepCall(server.stub(), request);
  EXPECT_EQ(stream.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(stream.status), Contains("options.max_multiplicity"));
  EXPECT_TRUE(stream.points.empty());
}

// Only a malformed request is rejected whole: points the model rejects are streamed,
// each with its violations, even when that is every point.
TEST(SweepRpc, AGridOnWhichNoPointResolvesStreamsEveryPointWithItsViolations) {
  TestServer server;
  v1::SweepRequest request;
  request.mutable_model()->mutable_loading()->set_frequency_hz(0.0);
  request.mutable_inner()->set_parameter(v1::SWEEP_PARAMETER_LOAD_RATIO);
  request.mutable_inner()->add_values(0.5);
  request.mutable_inner()->add_values(0.7);
  const SweepStream stream = RunSweepCall(server.stub(), request);
  ASSERT_TRUE(stream.status.ok()) << stream.status.error_message();
  ASSERT_EQ(stream.points.size(), 2u);
  for (const v1::SweepPoint& point : stream.points) {
    ASSERT_TRUE(point.has_invalid());
    ASSERT_EQ(point.invalid().violations_size(), 1);
    EXPECT_EQ(point.invalid().violations(0).field(), "model.loading.frequency_hz");
  }
}

// The issue that led to the shared plan: this grid used to be accepted, both inner
// points labelled with load ratios the outer force amplitude had overridden.
TEST(SweepRpc, AxesOverBothFormsOfTheAmplitudeAreRejectedNamingBoth) {
  TestServer server;
  v1::SweepRequest request;
  request.mutable_inner()->set_parameter(v1::SWEEP_PARAMETER_LOAD_RATIO);
  request.mutable_inner()->add_values(0.5);
  request.mutable_inner()->add_values(0.9);
  request.mutable_outer()->set_parameter(v1::SWEEP_PARAMETER_FORCE_AMPLITUDE_N);
  request.mutable_outer()->add_values(1000.0);
  request.mutable_outer()->add_values(2000.0);
  const SweepStream stream = RunSweepCall(server.stub(), request);
  EXPECT_EQ(stream.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(stream.status), Contains("inner.parameter"));
  EXPECT_THAT(BadRequestFields(stream.status), Contains("outer.parameter"));
  EXPECT_TRUE(stream.points.empty());
}

TEST(SweepRpc, ARangeIsLaidOutByTheServerLikeCoresPlan) {
  TestServer server;
  v1::SweepRequest request;
  request.mutable_inner()->set_parameter(v1::SWEEP_PARAMETER_LOAD_RATIO);
  request.mutable_inner()->mutable_range()->set_start(0.3);
  request.mutable_inner()->mutable_range()->set_stop(1.2);
  request.mutable_inner()->mutable_range()->set_steps(7);
  request.mutable_options()->set_samples_per_period(64);
  const SweepStream stream = RunSweepCall(server.stub(), request);
  ASSERT_TRUE(stream.status.ok()) << stream.status.error_message();
  core::SweepSpec spec;
  spec.inner = core::SweepAxis::Linear(core::SweepParameter::kLoadRatio, 0.3, 1.2, 7);
  const core::SweepPlan plan(spec);
  ASSERT_EQ(stream.points.size(), 7u);
  for (const v1::SweepPoint& point : stream.points) {
    EXPECT_EQ(point.inner_value(), plan.inner_values()[point.inner_index()]);
  }
}

// A range asks for nothing large in bytes; the server counts it before it builds it.
TEST(SweepRpc, AnOversizedRangeIsResourceExhaustedNamingTheLimit) {
  TestServer server;
  v1::SweepRequest request;
  request.mutable_inner()->set_parameter(v1::SWEEP_PARAMETER_LOAD_RATIO);
  request.mutable_inner()->mutable_range()->set_start(0.5);
  request.mutable_inner()->mutable_range()->set_stop(1.0);
  request.mutable_inner()->mutable_range()->set_steps(100'000'000);
  const SweepStream stream = RunSweepCall(server.stub(), request);
  EXPECT_EQ(stream.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(BadRequestFields(stream.status), Contains("inner.range.steps"));
  EXPECT_THAT(stream.status.error_message(), HasSubstr("max_sweep_points"));
}

TEST(SweepRpc, SelectedPointsComeWithTheirIndicesInTheWholeGrid) {
  TestServer server;
  v1::SweepRequest request = TwoDimensionalSweep();
  v1::IndexRange* range = request.add_points();
  range->set_begin(5);
  range->set_end(9);
  const SweepStream part = RunSweepCall(server.stub(), request);
  ASSERT_TRUE(part.status.ok()) << part.status.error_message();
  ASSERT_EQ(part.points.size(), 4u);
  std::set<std::uint64_t> indices;
  for (const v1::SweepPoint& point : part.points) {
    indices.insert(point.index());
    EXPECT_EQ(point.total(), 4u);
  }
  EXPECT_EQ(indices, (std::set<std::uint64_t>{5, 6, 7, 8}));
  ExpectSameAsCoreAt(part, TwoDimensionalSweep());
}

TEST(SweepRpc, APointThatDoesNotResolveIsReportedInvalidAndTheOthersStillRun) {
  TestServer server;
  v1::SweepRequest request;
  request.mutable_inner()->set_parameter(v1::SWEEP_PARAMETER_LOAD_RATIO);
  request.mutable_inner()->add_values(0.5);
  request.mutable_inner()->add_values(0.0);
  request.mutable_options()->set_samples_per_period(64);
  const SweepStream stream = RunSweepCall(server.stub(), request);
  ASSERT_TRUE(stream.status.ok()) << stream.status.error_message();
  ASSERT_EQ(stream.points.size(), 2u);
  for (const v1::SweepPoint& point : stream.points) {
    if (point.index() == 0) {
      ASSERT_TRUE(point.has_result());
      EXPECT_EQ(point.result().outcome(), v1::STEADY_OUTCOME_CONVERGED);
    } else {
      ASSERT_TRUE(point.has_invalid());
      ASSERT_EQ(point.invalid().violations_size(), 1);
      EXPECT_EQ(point.invalid().violations(0).field(), "model.loading.forces.load_ratio");
      EXPECT_THAT(point.invalid().violations(0).description(), HasSubstr("is 0"));
    }
  }
}

TEST(SweepRpc, AGridOverThePointLimitIsResourceExhausted) {
  TestServer server;
  v1::SweepRequest request;
  request.mutable_inner()->set_parameter(v1::SWEEP_PARAMETER_LOAD_RATIO);
  for (int i = 0; i < 400; ++i) request.mutable_inner()->add_values(0.1 + 0.001 * i);
  request.mutable_outer()->set_parameter(v1::SWEEP_PARAMETER_FREQUENCY_HZ);
  for (int i = 0; i < 300; ++i) request.mutable_outer()->add_values(10.0 + 0.01 * i);
  const SweepStream stream = RunSweepCall(server.stub(), request);
  EXPECT_EQ(stream.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
}

TEST(SweepRpc, CancellingASweepStopsIt) {
  TestServer server;
  v1::SweepRequest request;
  request.mutable_inner()->set_parameter(v1::SWEEP_PARAMETER_LOAD_RATIO);
  for (int i = 0; i < 5000; ++i) request.mutable_inner()->add_values(0.1 + 1e-4 * i);
  grpc::ClientContext context;
  auto reader = server.stub().Sweep(&context, request);
  v1::SweepPoint point;
  ASSERT_TRUE(reader->Read(&point));
  context.TryCancel();
  while (reader->Read(&point)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_TRUE(server.WaitUntilIdle());
}

TEST(SweepRpc, ABigSweepGivesBorrowedWorkersBackToOtherCalls) {
  TestServer server;  // two workers: the sweep's own and one it borrows
  v1::SweepRequest request;
  request.mutable_inner()->set_parameter(v1::SWEEP_PARAMETER_LOAD_RATIO);
  for (int i = 0; i < 20000; ++i) request.mutable_inner()->add_values(0.1 + 1e-5 * i);
  grpc::ClientContext context;
  auto reader = server.stub().Sweep(&context, request);
  v1::SweepPoint point;
  ASSERT_TRUE(reader->Read(&point));

  v1::SteadyStateRequest steady_request;
  steady_request.mutable_model()->mutable_loading()->mutable_forces()->set_load_ratio(3.0);
  v1::SteadyStateResponse steady;
  EXPECT_TRUE(CallSteadyState(server.stub(), steady_request, &steady).ok());
  ASSERT_TRUE(reader->Read(&point));
  EXPECT_LT(point.completed(), point.total());  // answered while the sweep still ran
  context.TryCancel();
  while (reader->Read(&point)) {
  }
  reader->Finish();
}

// A client that stops reading: its stream fills up (a small window makes that quick),
// and then only the sweep's own worker may wait for it. The borrowed one must go back,
// so that SteadyState calls from elsewhere still run.
grpc::ChannelArguments SmallWindowArguments() {
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
  args.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 1024);
  return args;
}

TEST(SweepRpc, AClientThatStopsReadingHoldsOnlyTheSweepsOwnWorker) {
  TestServer server;  // two workers: the sweep's own and one it borrows
  const std::unique_ptr<v1::GearRattle::Stub> sweep_stub = server.NewStub(SmallWindowArguments());
  v1::SweepRequest request;
  request.mutable_inner()->set_parameter(v1::SWEEP_PARAMETER_LOAD_RATIO);
  for (int i = 0; i < 20000; ++i) request.mutable_inner()->add_values(0.1 + 1e-5 * i);
  request.mutable_options()->set_samples_per_period(64);
  grpc::ClientContext context;
  auto reader = sweep_stub->Sweep(&context, request);
  v1::SweepPoint point;
  ASSERT_TRUE(reader->Read(&point));
  // Reads nothing more: the windows and the server's queue fill within milliseconds.
  std::this_thread::sleep_for(std::chrono::seconds(1));

  // Two at once, so that a single free worker serves them one after the other.
  auto steady = [&server](double load_ratio) {
    grpc::ClientContext steady_context;
    steady_context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
    v1::SteadyStateRequest steady_request;
    steady_request.mutable_model()->mutable_loading()->mutable_forces()->set_load_ratio(load_ratio);
    steady_request.mutable_options()->set_samples_per_period(64);
    v1::SteadyStateResponse response;
    return server.stub().SteadyState(&steady_context, steady_request, &response);
  };
  auto first = std::async(std::launch::async, steady, 3.0);
  auto second = std::async(std::launch::async, steady, 4.0);
  const grpc::Status first_status = first.get();
  const grpc::Status second_status = second.get();
  EXPECT_TRUE(first_status.ok()) << first_status.error_message();
  EXPECT_TRUE(second_status.ok()) << second_status.error_message();

  ASSERT_TRUE(reader->Read(&point));
  EXPECT_LT(point.completed(), point.total());  // the sweep was still stalled
  context.TryCancel();
  while (reader->Read(&point)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_TRUE(server.WaitUntilIdle());
}

// A slow reader with a small window keeps the stream full, so that borrowed workers
// leave in the middle of continuation lines and hand the rest back. The points must
// still be exactly those of core's continuation, each started from its predecessor's
// last strobe point: the start state is part of the cache key, so the keys show it
// even where every start leads to the same orbit.
void ExpectEachPointStartsFromItsPredecessor(v1::Continuation direction) {
  SCOPED_TRACE(v1::Continuation_Name(direction));
  ServiceConfig config = TestServer::DefaultConfig();
  config.workers = 4;
  TestServer server(config);
  const std::unique_ptr<v1::GearRattle::Stub> sweep_stub = server.NewStub(SmallWindowArguments());
  constexpr int kInner = 12;
  v1::SweepRequest request;
  request.mutable_inner()->set_parameter(v1::SWEEP_PARAMETER_LOAD_RATIO);
  for (int i = 0; i < kInner; ++i) request.mutable_inner()->add_values(0.1 + 0.1 * i);
  request.mutable_outer()->set_parameter(v1::SWEEP_PARAMETER_FREQUENCY_HZ);
  for (double f : {15.0, 20.0, 25.0, 30.0}) request.mutable_outer()->add_values(f);
  request.mutable_options()->set_samples_per_period(64);
  request.set_continuation(direction);
  grpc::ClientContext context;
  auto reader = sweep_stub->Sweep(&context, request);
  SweepStream stream;
  v1::SweepPoint point;
  while (reader->Read(&point)) {
    stream.points.push_back(point);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  stream.status = reader->Finish();
  ASSERT_TRUE(stream.status.ok()) << stream.status.error_message();
  for (std::size_t i = 0; i < stream.points.size(); ++i) {
    EXPECT_EQ(stream.points[i].completed(), i + 1);
  }
  if (direction == v1::CONTINUATION_FORWARD) ExpectSameAsCore(stream, request);

  const bool backward = direction == v1::CONTINUATION_BACKWARD;
  std::map<std::uint64_t, const v1::SweepPoint*> by_index;
  for (const v1::SweepPoint& p : stream.points) by_index[p.index()] = &p;
  ASSERT_EQ(by_index.size(), 48u);
  for (const auto& [index, p] : by_index) {
    core::ModelInputSpecs specs;
    specs.loading.load_ratio = core::kDefaultLoadRatio;
    core::ApplySweepValue(core::SweepParameter::kLoadRatio, p->inner_value(), &specs);
    core::ApplySweepValue(core::SweepParameter::kFrequencyHz, p->outer_value(), &specs);
    core::SteadyStateOptions options;
    options.samples_per_period = 64;
    if (backward ? p->inner_index() + 1 < kInner : p->inner_index() > 0) {
      const v1::SweepPoint& before = *by_index.at(backward ? index + 1 : index - 1);
      if (before.result().converged()) {
        options.initial_state = {before.result().strobe().x_m(), before.result().strobe().v_m_s()};
      }
    }
    const core::Model model =
        core::ResolveModel(specs.gear_pair, specs.loading, core::DampingLaw::kNonlinear).model;
    EXPECT_EQ(p->cache_key(), SteadyStateCacheKey(model, options, "test")) << "point " << index;
  }
}

TEST(SweepRpc, ForwardLinesHandedBackBySlowClientsStartEachPointFromItsPredecessor) {
  ExpectEachPointStartsFromItsPredecessor(v1::CONTINUATION_FORWARD);
}

TEST(SweepRpc, BackwardLinesHandedBackBySlowClientsStartEachPointFromItsPredecessor) {
  ExpectEachPointStartsFromItsPredecessor(v1::CONTINUATION_BACKWARD);
}

// ---------------------------------------------------------------------------------
// Describe, capacity and draining

TEST(DescribeRpc, ReportsVersionsLimitsDefaultsAndSweepParameters) {
  TestServer server;
  grpc::ClientContext context;
  v1::DescribeResponse response;
  ASSERT_TRUE(server.stub().Describe(&context, v1::DescribeRequest{}, &response).ok());
  EXPECT_EQ(response.model_version(), core::kModelVersion);
  EXPECT_EQ(response.solver_version(), core::kSolverVersion);
  EXPECT_EQ(response.sundials_version(), core::SundialsVersion());
  EXPECT_EQ(response.grpc_version(), grpc::Version());
  EXPECT_FALSE(response.server_version().empty());
  EXPECT_FALSE(response.build().empty());
  EXPECT_EQ(response.limits().max_samples_per_simulation(), 100'000'000u);
  EXPECT_EQ(response.limits().max_sweep_points(), 100'000u);
  EXPECT_EQ(response.limits().default_chunk_samples(), 4096u);
  EXPECT_EQ(response.defaults().gear_pair().pinion_teeth(), 25);
  EXPECT_EQ(response.defaults().loading().forces().load_ratio(), 0.5);
  EXPECT_EQ(response.steady_defaults().max_periods(), 2000);
  EXPECT_EQ(response.sweep_parameters_size(), 25);
  EXPECT_THAT(response.sweep_parameters(), Contains("excitation_scale"));
  EXPECT_EQ(response.limits().max_gearbox_gears(), 15u);
  EXPECT_EQ(response.loose_gear_defaults().firing_order(), 2.0);
  EXPECT_THAT(response.sweep_parameters(), Contains("mesh_stiffness_n_per_m"));
  EXPECT_THAT(response.cache_backend(), HasSubstr("memory"));
  EXPECT_EQ(response.workers(), 2);
}

TEST(Capacity, AFullWorkerQueueIsResourceExhausted) {
  ServiceConfig config = TestServer::DefaultConfig();
  config.workers = 1;
  config.queue_capacity = 0;
  TestServer server(config);
  grpc::ClientContext context;
  auto reader = server.stub().Simulate(&context, LongSimulation());
  v1::SimulateResponse response;
  ASSERT_TRUE(reader->Read(&response));  // the only worker is busy now

  v1::SteadyStateResponse steady;
  EXPECT_EQ(CallSteadyState(server.stub(), v1::SteadyStateRequest{}, &steady).error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  context.TryCancel();
  while (reader->Read(&response)) {
  }
  reader->Finish();
}

TEST(Draining, NewCallsAreUnavailableAndRunningOnesCanBeCancelled) {
  TestServer server;
  grpc::ClientContext context;
  auto reader = server.stub().Simulate(&context, LongSimulation());
  v1::SimulateResponse response;
  ASSERT_TRUE(reader->Read(&response));

  server.service().StartDraining();
  v1::SteadyStateResponse steady;
  EXPECT_EQ(CallSteadyState(server.stub(), v1::SteadyStateRequest{}, &steady).error_code(),
            grpc::StatusCode::UNAVAILABLE);
  grpc::ClientContext describe_context;
  v1::DescribeResponse describe;
  EXPECT_EQ(server.stub().Describe(&describe_context, {}, &describe).error_code(),
            grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(RunSimulate(server.stub(), LongSimulation()).status.error_code(),
            grpc::StatusCode::UNAVAILABLE);

  EXPECT_FALSE(server.WaitUntilIdle(std::chrono::milliseconds(100)));  // still running
  server.service().CancelAll();
  while (reader->Read(&response)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_TRUE(server.WaitUntilIdle());
}

}  // namespace
}  // namespace gearrattle::server
