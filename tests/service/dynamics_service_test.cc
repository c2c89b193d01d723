// The dynamics RPCs end to end, in process: PeriodicOrbit, Continue, Lyapunov and
// Bifurcation give core's numbers bit for bit, go through the cache where they are pure
// functions of the request, and reject bad or oversized requests naming the field.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "gearrattle/bifurcation.h"
#include "gearrattle/continuation.h"
#include "gearrattle/lyapunov.h"
#include "gearrattle/periodic_orbit.h"
#include "gearrattle/steady_state.h"
#include "service/test_server.h"

namespace gearrattle::server {
namespace {

using ::testing::Contains;

// GSLD at alpha 5: bistable between its folds (about 4989 and 5686 Hz).
v1::ModelSpec Gsld5(double frequency_hz) {
  v1::ModelSpec spec;
  spec.set_damping(v1::DAMPING_LAW_LINEAR);
  spec.mutable_loading()->mutable_forces()->set_load_ratio(5.0);
  spec.mutable_loading()->set_frequency_hz(frequency_hz);
  return spec;
}

core::Model CoreModel(core::DampingLaw law, double load_ratio, double frequency_hz) {
  core::LoadingSpec loading;
  loading.load_ratio = load_ratio;
  loading.frequency_hz = frequency_hz;
  return core::ResolveModel(core::GearPairSpec{}, loading, law).model;
}

struct ContinueStream {
  grpc::Status status;
  std::vector<v1::ContinueResponse> messages;
};

ContinueStream RunContinue(v1::GearRattle::Stub& stub, const v1::ContinueRequest& request) {
  grpc::ClientContext context;
  ContinueStream out;
  auto reader = stub.Continue(&context, request);
  v1::ContinueResponse message;
  while (reader->Read(&message)) out.messages.push_back(message);
  out.status = reader->Finish();
  return out;
}

struct DiagramStream {
  grpc::Status status;
  std::vector<v1::DiagramPoint> points;
};

DiagramStream RunBifurcation(v1::GearRattle::Stub& stub, const v1::BifurcationRequest& request) {
  grpc::ClientContext context;
  DiagramStream out;
  auto reader = stub.Bifurcation(&context, request);
  v1::DiagramPoint point;
  while (reader->Read(&point)) out.points.push_back(point);
  out.status = reader->Finish();
  return out;
}

// ---------------------------------------------------------------------------------
// Floquet multipliers in SteadyState

TEST(SteadyStateRpc, CarriesCoresFloquetMultipliersAndStabilityFromTheCacheToo) {
  TestServer server;
  v1::SteadyStateRequest request;
  request.mutable_model()->mutable_loading()->mutable_forces()->set_load_ratio(0.9);
  request.mutable_model()->mutable_loading()->set_frequency_hz(1000.0);
  const core::SteadyStateResult core_result =
      core::SolveSteadyState(CoreModel(core::DampingLaw::kNonlinear, 0.9, 1000.0), {});
  ASSERT_TRUE(core_result.floquet.computed);
  for (int call = 0; call < 2; ++call) {
    grpc::ClientContext context;
    v1::SteadyStateResponse response;
    ASSERT_TRUE(server.stub().SteadyState(&context, request, &response).ok());
    EXPECT_EQ(response.cache_hit(), call == 1);
    const v1::SteadyResult& r = response.result();
    ASSERT_EQ(r.floquet_multipliers_size(), 2);
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(r.floquet_multipliers(i).re(), core_result.floquet.multipliers[i].re);
      EXPECT_EQ(r.floquet_multipliers(i).im(), core_result.floquet.multipliers[i].im);
      EXPECT_EQ(r.floquet_log_moduli(i), core_result.floquet.multipliers[i].log_modulus);
    }
    EXPECT_EQ(r.stable(), core_result.floquet.stable);
    EXPECT_EQ(r.metrics().grazing_margin_m(), core_result.metrics.grazing_margin_m);
  }
}

// ---------------------------------------------------------------------------------
// PeriodicOrbit

TEST(PeriodicOrbitRpc, FindsTheUnstableOrbitBetweenTheFoldsAndServesItFromTheCache) {
  TestServer server;
  v1::PeriodicOrbitRequest request;
  *request.mutable_model() = Gsld5(5400.0);
  request.mutable_model()->mutable_initial_state()->set_x_m(4.88e-5);
  request.mutable_model()->mutable_initial_state()->set_v_m_s(0.012);
  core::ShootingOptions options;
  options.guess = {4.88e-5, 0.012};
  const core::SteadyStateResult expected =
      core::FindPeriodicOrbit(CoreModel(core::DampingLaw::kLinear, 5.0, 5400.0), options);
  ASSERT_TRUE(expected.converged());
  for (int call = 0; call < 2; ++call) {
    grpc::ClientContext context;
    v1::SteadyStateResponse response;
    ASSERT_TRUE(server.stub().PeriodicOrbit(&context, request, &response).ok());
    EXPECT_EQ(response.cache_hit(), call == 1);
    EXPECT_TRUE(response.result().converged());
    EXPECT_FALSE(response.result().stable());
    EXPECT_EQ(response.result().strobe().x_m(), expected.poincare_points.back().x_m);
    EXPECT_GT(response.result().floquet_multipliers(0).re(), 1.0);
  }
}

TEST(PeriodicOrbitRpc, AZeroMultiplicityIsInvalidArgumentNamingIt) {
  TestServer server;
  v1::PeriodicOrbitRequest request;
  request.mutable_options()->set_multiplicity(0);
  grpc::ClientContext context;
  v1::SteadyStateResponse response;
  const grpc::Status status = server.stub().PeriodicOrbit(&context, request, &response);
  ASSERT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(status), Contains("options.multiplicity"));
}

// ---------------------------------------------------------------------------------
// Continue

v1::ContinueRequest Gsld5Branch(double from, double to) {
  v1::ContinueRequest request;
  *request.mutable_model() = Gsld5(from);
  request.mutable_options()->set_samples_per_period(64);
  request.mutable_continuation()->set_parameter(v1::SWEEP_PARAMETER_FREQUENCY_HZ);
  request.mutable_continuation()->set_start(from);
  request.mutable_continuation()->set_stop(to);
  return request;
}

TEST(ContinueRpc, StreamsTheModelThenCoresBranchPointByPointThenTheSummary) {
  TestServer server;
  const ContinueStream stream = RunContinue(server.stub(), Gsld5Branch(2000.0, 9000.0));
  ASSERT_TRUE(stream.status.ok()) << stream.status.error_message();
  ASSERT_GE(stream.messages.size(), 3u);
  EXPECT_TRUE(stream.messages.front().has_model());
  EXPECT_EQ(stream.messages.front().model().period_s(), 1.0 / 2000.0);
  ASSERT_TRUE(stream.messages.back().has_summary());

  core::ContinuationSpec spec;
  spec.damping_law = core::DampingLaw::kLinear;
  spec.loading.load_ratio = 5.0;
  spec.start = 2000.0;
  spec.stop = 9000.0;
  spec.steady.samples_per_period = 64;
  spec.steady.keep_orbit_samples = false;
  std::vector<core::BranchPoint> expected;
  const core::ContinuationSummary summary =
      core::Continue(spec, nullptr, [&](const core::BranchPoint& p) { expected.push_back(p); });
  ASSERT_EQ(stream.messages.size(), expected.size() + 2);
  int folds = 0;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const v1::BranchPoint& point = stream.messages[i + 1].point();
    EXPECT_EQ(point.index(), i);
    EXPECT_EQ(point.value(), expected[i].value);
    EXPECT_EQ(point.orbit().strobe().x_m(), expected[i].orbit.poincare_points.back().x_m);
    EXPECT_EQ(point.orbit().stable(), expected[i].orbit.floquet.stable);
    if (point.event() == v1::BRANCH_EVENT_FOLD) ++folds;
  }
  EXPECT_EQ(folds, 2);
  const v1::BranchSummary& last = stream.messages.back().summary();
  EXPECT_EQ(last.end(), v1::BRANCH_END_LEFT_INTERVAL);
  EXPECT_EQ(last.points(), summary.points);
}

TEST(ContinueRpc, TheInitialStateAsParameterIsInvalidArgumentNamingIt) {
  TestServer server;
  v1::ContinueRequest request = Gsld5Branch(0.0, 1e-5);
  request.mutable_continuation()->set_parameter(v1::SWEEP_PARAMETER_X0_M);
  const ContinueStream stream = RunContinue(server.stub(), request);
  ASSERT_EQ(stream.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(stream.status), Contains("continuation.parameter"));
  EXPECT_TRUE(stream.messages.empty());
}

TEST(ContinueRpc, AStartWhereTheModelDoesNotResolveIsInvalidArgumentNamingTheModelField) {
  TestServer server;
  v1::ContinueRequest request = Gsld5Branch(2000.0, 3000.0);
  request.mutable_continuation()->set_parameter(v1::SWEEP_PARAMETER_DAMPING_RATIO);
  request.mutable_continuation()->set_start(-0.1);
  request.mutable_continuation()->set_stop(0.1);
  const ContinueStream stream = RunContinue(server.stub(), request);
  ASSERT_EQ(stream.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(stream.status), Contains("model.gear_pair.damping_ratio"));
}

TEST(ContinueRpc, MorePointsThanTheLimitIsResourceExhaustedNamingMaxPoints) {
  ServiceConfig config = TestServer::DefaultConfig();
  config.limits.max_branch_points = 50;
  TestServer server(config);
  v1::ContinueRequest request = Gsld5Branch(2000.0, 9000.0);
  request.mutable_continuation()->set_max_points(51);
  const ContinueStream stream = RunContinue(server.stub(), request);
  ASSERT_EQ(stream.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(BadRequestFields(stream.status), Contains("continuation.max_points"));
}

TEST(ContinueRpc, CancellingABranchStopsIt) {
  TestServer server;
  v1::ContinueRequest request = Gsld5Branch(2000.0, 9000.0);
  request.mutable_options()->set_samples_per_period(2048);
  request.mutable_continuation()->set_max_step(1e-4);  // tens of thousands of points
  request.mutable_continuation()->set_max_points(10000);
  grpc::ClientContext context;
  auto reader = server.stub().Continue(&context, request);
  v1::ContinueResponse message;
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(reader->Read(&message));
  context.TryCancel();
  while (reader->Read(&message)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_TRUE(server.WaitUntilIdle());
}

// ---------------------------------------------------------------------------------
// Lyapunov

TEST(LyapunovRpc, GivesCoresExponentsAndServesARepeatFromTheCache) {
  TestServer server;
  v1::LyapunovRequest request;
  request.mutable_model()->mutable_loading()->mutable_forces()->set_load_ratio(0.3);
  request.mutable_model()->mutable_loading()->set_frequency_hz(1000.0);
  request.mutable_options()->set_periods(2000);
  request.mutable_options()->set_strobe_points(10);
  core::LyapunovOptions options;
  options.periods = 2000;
  options.strobe_points = 10;
  const core::LyapunovResult expected =
      core::ComputeLyapunov(CoreModel(core::DampingLaw::kNonlinear, 0.3, 1000.0), options);
  for (int call = 0; call < 2; ++call) {
    grpc::ClientContext context;
    v1::LyapunovResponse response;
    ASSERT_TRUE(server.stub().Lyapunov(&context, request, &response).ok());
    EXPECT_EQ(response.cache_hit(), call == 1);
    const v1::AttractorResult& r = response.result();
    ASSERT_EQ(r.exponents_size(), 2);
    EXPECT_EQ(r.exponents(0), expected.exponents[0]);
    EXPECT_EQ(r.exponents(1), expected.exponents[1]);
    EXPECT_EQ(r.verdict(), v1::ATTRACTOR_VERDICT_CHAOTIC);
    EXPECT_EQ(r.contact_fraction(), expected.contact_fraction);
    ASSERT_EQ(r.strobe_x_m_size(), 10);
    EXPECT_EQ(r.strobe_x_m(9), expected.final_state.x_m);
  }
}

TEST(LyapunovRpc, BadAndOversizedOptionsNameTheField) {
  ServiceConfig config = TestServer::DefaultConfig();
  config.limits.max_lyapunov_periods = 5000;
  TestServer server(config);
  v1::LyapunovRequest request;
  request.mutable_options()->set_periods(1);
  grpc::ClientContext bad_context;
  v1::LyapunovResponse response;
  grpc::Status status = server.stub().Lyapunov(&bad_context, request, &response);
  ASSERT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(status), Contains("options.periods"));

  request.mutable_options()->set_periods(4500);  // + 1000 transient periods > 5000
  grpc::ClientContext big_context;
  status = server.stub().Lyapunov(&big_context, request, &response);
  ASSERT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(BadRequestFields(status), Contains("options.periods"));
}

// ---------------------------------------------------------------------------------
// Bifurcation

v1::BifurcationRequest FrequencyDiagram(double from, double to, std::uint32_t steps) {
  v1::BifurcationRequest request;
  request.mutable_model()->mutable_loading()->mutable_forces()->set_load_ratio(0.5);
  request.mutable_axis()->set_parameter(v1::SWEEP_PARAMETER_FREQUENCY_HZ);
  request.mutable_axis()->mutable_range()->set_start(from);
  request.mutable_axis()->mutable_range()->set_stop(to);
  request.mutable_axis()->mutable_range()->set_steps(steps);
  request.set_direction(v1::DIAGRAM_DIRECTION_BOTH);
  request.mutable_options()->set_transient_periods(200);
  request.mutable_options()->set_periods(100);
  return request;
}

TEST(BifurcationRpc, StreamsCoresDiagramInPassOrderAndARepeatFromTheCache) {
  TestServer server;
  core::BifurcationSpec spec;
  spec.sweep.loading.load_ratio = 0.5;
  spec.sweep.inner = core::SweepAxis::Linear(core::SweepParameter::kFrequencyHz, 2950.0, 3150.0, 5);
  spec.direction = core::DiagramDirection::kBoth;
  spec.attractor.transient_periods = 200;
  spec.attractor.periods = 100;  // strobe_points: the diagram default (64)
  std::vector<core::DiagramPoint> expected;
  core::TraceBifurcationDiagram(spec, nullptr,
                                [&](const core::DiagramPoint& p) { expected.push_back(p); });
  ASSERT_EQ(expected.size(), 10u);
  for (int call = 0; call < 2; ++call) {
    const DiagramStream stream = RunBifurcation(server.stub(), FrequencyDiagram(2950.0, 3150.0, 5));
    ASSERT_TRUE(stream.status.ok()) << stream.status.error_message();
    ASSERT_EQ(stream.points.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
      const v1::DiagramPoint& point = stream.points[i];
      EXPECT_EQ(point.index(), i);
      EXPECT_EQ(point.total(), 10u);
      EXPECT_EQ(point.value(), expected[i].value);
      EXPECT_EQ(point.direction(), i < 5 ? v1::DIAGRAM_DIRECTION_UP : v1::DIAGRAM_DIRECTION_DOWN);
      EXPECT_EQ(point.result().exponents(0), expected[i].attractor.exponents[0]);
      EXPECT_EQ(point.result().strobe_x_m_size(), 64);
      EXPECT_EQ(point.cache_hit(), call == 1);
    }
  }
}

TEST(BifurcationRpc, AValueTheModelRejectsIsStreamedInvalidAndThePassGoesOn) {
  TestServer server;
  v1::BifurcationRequest request = FrequencyDiagram(0.0, 0.0, 1);
  request.mutable_axis()->clear_range();
  request.mutable_axis()->set_parameter(v1::SWEEP_PARAMETER_DAMPING_RATIO);
  for (double zeta : {0.05, -1.0, 0.07}) request.mutable_axis()->add_values(zeta);
  request.set_direction(v1::DIAGRAM_DIRECTION_UP);
  const DiagramStream stream = RunBifurcation(server.stub(), request);
  ASSERT_TRUE(stream.status.ok()) << stream.status.error_message();
  ASSERT_EQ(stream.points.size(), 3u);
  EXPECT_TRUE(stream.points[0].has_result());
  ASSERT_TRUE(stream.points[1].has_invalid());
  EXPECT_EQ(stream.points[1].invalid().violations(0).field(), "model.gear_pair.damping_ratio");
  EXPECT_TRUE(stream.points[2].has_result());
}

TEST(BifurcationRpc, AnAxisOverTheInitialStateIsInvalidAndTooManyValuesExhausted) {
  ServiceConfig config = TestServer::DefaultConfig();
  config.limits.max_diagram_values = 100;
  TestServer server(config);
  v1::BifurcationRequest request = FrequencyDiagram(0.0, 1e-5, 3);
  request.mutable_axis()->set_parameter(v1::SWEEP_PARAMETER_X0_M);
  DiagramStream stream = RunBifurcation(server.stub(), request);
  ASSERT_EQ(stream.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(stream.status), Contains("axis.parameter"));

  stream = RunBifurcation(server.stub(), FrequencyDiagram(1000.0, 2000.0, 101));
  ASSERT_EQ(stream.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(BadRequestFields(stream.status), Contains("axis.range.steps"));
}

TEST(DescribeRpc, ReportsTheDynamicsLimitsAndDefaults) {
  TestServer server;
  grpc::ClientContext context;
  v1::DescribeResponse response;
  ASSERT_TRUE(server.stub().Describe(&context, v1::DescribeRequest(), &response).ok());
  const ServiceLimits limits;
  EXPECT_EQ(response.limits().max_branch_points(), limits.max_branch_points);
  EXPECT_EQ(response.limits().max_lyapunov_periods(), limits.max_lyapunov_periods);
  EXPECT_EQ(response.limits().max_diagram_values(), limits.max_diagram_values);
  EXPECT_EQ(response.lyapunov_defaults().periods(), core::LyapunovOptions{}.periods);
  EXPECT_EQ(response.diagram_defaults().strobe_points(), core::DefaultDiagramAttractor().strobe_points);
  EXPECT_EQ(response.shooting_defaults().multiplicity(), 1);
  EXPECT_EQ(response.continuation_defaults().max_points(), core::ContinuationSpec{}.max_points);
}

}  // namespace
}  // namespace gearrattle::server
