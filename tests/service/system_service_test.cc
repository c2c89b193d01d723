// SteadyState of a coupled system through the service: the answer is core's (the engine
// itself is checked against independent truth in tests/unit/system_engine_test.cc), the
// cache keys what changes the result and nothing else, bad systems are INVALID_ARGUMENT
// naming the field and the limits hold.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "cache/cache_key.h"
#include "gearrattle/system_continuation.h"
#include "gearrattle/system_lyapunov.h"
#include "gearrattle/system_simulate.h"
#include "gearrattle/system_steady_state.h"
#include "service/test_server.h"
#include "src/conversion.h"

namespace gearrattle::server {
namespace {

using ::testing::Contains;

void AddRows(const std::vector<std::vector<double>>& rows,
             google::protobuf::RepeatedPtrField<v1::MatrixRow>* out) {
  for (const std::vector<double>& row : rows) {
    out->Add()->mutable_values()->Add(row.begin(), row.end());
  }
}

// NLvib's two-DOF oscillator with a unilateral spring (its example 03): M = I,
// K = [[1, -1], [-1, 2]], C = 0.03 K, a stop on q1 at 1 with stiffness 100, 0.1 cos(W t)
// on q2; at W = 0.66 rad/s its orbit from rest hits the stop (docs/systems.md).
v1::SystemSpec TwoDof() {
  v1::SystemSpec s;
  s.add_coordinates("q1");
  s.add_coordinates("q2");
  AddRows({{1, 0}, {0, 1}}, s.mutable_mass());
  AddRows({{1, -1}, {-1, 2}}, s.mutable_stiffness());
  AddRows({{0.03, -0.03}, {-0.03, 0.06}}, s.mutable_damping());
  v1::SystemClearance* stop = s.add_clearances();
  stop->set_name("stop");
  stop->add_direction(1.0);
  stop->add_direction(0.0);
  stop->set_upper(1.0);
  stop->set_stiffness(100.0);
  s.mutable_forcing()->set_frequency_hz(0.66 / (2.0 * M_PI));
  v1::SystemHarmonic* h = s.mutable_forcing()->add_harmonics();
  h->set_order(1);
  h->add_amplitude(0.0);
  h->add_amplitude(0.1);
  h->add_phase_rad(0.0);
  h->add_phase_rad(M_PI / 2.0);
  return s;
}

struct Answer {
  grpc::Status status;
  v1::SteadyStateResponse response;
};

Answer Steady(TestServer& server, const v1::SystemSpec& system,
              const v1::SteadyOptions& options = {}) {
  v1::SteadyStateRequest request;
  *request.mutable_system() = system;
  *request.mutable_options() = options;
  grpc::ClientContext context;
  Answer answer;
  answer.status = server.stub().SteadyState(&context, request, &answer.response);
  return answer;
}

TEST(SystemSteadyState, AnswersWhatCoreComputesAndCachesIt) {
  TestServer server;
  const v1::SystemSpec system = TwoDof();
  const Answer first = Steady(server, system);
  ASSERT_TRUE(first.status.ok()) << first.status.error_message();
  const v1::SystemSteadyResult& r = first.response.system_result();
  ASSERT_TRUE(r.converged()) << r.message();
  EXPECT_FALSE(first.response.cache_hit());
  EXPECT_FALSE(first.response.has_result());  // the gear pair's fields stay empty

  const core::SystemSteadyResult direct =
      core::SolveSystemSteadyState(FromProto(system), ToSystemSteadyOptions({}, system));
  ASSERT_TRUE(direct.converged());
  // The same computation on the same inputs: bit for bit.
  ASSERT_EQ(r.strobe_state_size(), 4);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r.strobe_state(i), direct.strobe_states.back()[i]);
  EXPECT_EQ(r.multiplicity(), direct.multiplicity);
  EXPECT_EQ(r.input_power_w(), direct.input_power_w);
  ASSERT_EQ(r.floquet_multipliers_size(), 4);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(r.floquet_multipliers(i).re(), direct.floquet.multipliers[i].re);
    EXPECT_EQ(r.floquet_multipliers(i).im(), direct.floquet.multipliers[i].im);
  }
  ASSERT_EQ(r.coordinates_size(), 2);
  EXPECT_EQ(r.coordinates(1).name(), "q2");
  EXPECT_EQ(r.coordinates(1).fourier_amplitudes_size(), 9);
  ASSERT_EQ(r.clearances_size(), 1);
  EXPECT_GT(r.clearances(0).entries_upper(), 0);  // this orbit hits the stop
  // Power balance on a periodic orbit (core's own check is 1e-13 of the work scale; here
  // 1e-9 relative only says the fields were not mixed up).
  EXPECT_NEAR(r.input_power_w(), r.dissipated_power_w(), 1e-9 * r.input_power_w());

  const Answer second = Steady(server, system);
  ASSERT_TRUE(second.status.ok());
  EXPECT_TRUE(second.response.cache_hit());
  EXPECT_EQ(second.response.cache_key(), first.response.cache_key());
  EXPECT_EQ(second.response.system_result().SerializeAsString(), r.SerializeAsString());
}

TEST(SystemSteadyState, KeysWhatChangesTheResultAndNothingElse) {
  v1::SystemSpec undamped = TwoDof();
  undamped.clear_damping();
  v1::SystemSpec zero_damping = undamped;
  AddRows({{0, 0}, {0, 0}}, zero_damping.mutable_damping());
  const core::SystemSteadyOptions options;
  const std::string key = SystemSteadyStateCacheKey(FromProto(undamped), options, "s");
  // A zero matrix omitted or spelled out is the same system.
  EXPECT_EQ(SystemSteadyStateCacheKey(FromProto(zero_damping), options, "s"), key);
  // An entry, a stop, a name (it is in the result), the solver: each is another key.
  v1::SystemSpec stiffer = undamped;
  stiffer.mutable_stiffness(1)->set_values(1, 2.5);
  v1::SystemSpec wider = undamped;
  wider.mutable_clearances(0)->set_upper(1.1);
  v1::SystemSpec renamed = undamped;
  renamed.set_coordinates(0, "flywheel");
  core::SystemSteadyOptions cvode;
  cvode.solver.kind = core::SolverKind::kCvode;
  for (const std::string& other :
       {SystemSteadyStateCacheKey(FromProto(stiffer), options, "s"),
        SystemSteadyStateCacheKey(FromProto(wider), options, "s"),
        SystemSteadyStateCacheKey(FromProto(renamed), options, "s"),
        SystemSteadyStateCacheKey(FromProto(undamped), cvode, "s"),
        SystemSteadyStateCacheKey(FromProto(undamped), options, "other salt")}) {
    EXPECT_NE(other, key);
  }
}

TEST(SystemSteadyState, NamesTheFieldOfEveryBadSystem) {
  ServiceConfig config = TestServer::DefaultConfig();
  config.limits.system.max_coordinates = 4;
  TestServer server(config);
  struct Bad {
    std::string field;
    void (*spoil)(v1::SystemSpec*);
  };
  const std::vector<Bad> cases = {
      {"system.mass", [](v1::SystemSpec* s) { s->mutable_mass(1)->set_values(1, -1.0); }},
      {"system.stiffness[0].values[1]",
       [](v1::SystemSpec* s) { s->mutable_stiffness(0)->set_values(1, -0.5); }},
      {"system.damping[1].values", [](v1::SystemSpec* s) { s->mutable_damping(1)->add_values(0); }},
      {"system.mass[0].values[0]", [](v1::SystemSpec* s) {
         s->mutable_mass(0)->set_values(0, std::numeric_limits<double>::quiet_NaN());
       }},
      {"system.clearances[0].lower", [](v1::SystemSpec* s) { s->mutable_clearances(0)->set_lower(1.0); }},
      {"system.clearances[0].direction",
       [](v1::SystemSpec* s) { s->mutable_clearances(0)->add_direction(1.0); }},
      {"system.forcing.frequency_hz", [](v1::SystemSpec* s) { s->mutable_forcing()->set_frequency_hz(0); }},
      {"system.initial_state.q", [](v1::SystemSpec* s) { s->mutable_initial_state()->add_q(0.1); }},
      {"system.solver.kind",
       [](v1::SystemSpec* s) { s->mutable_solver()->set_kind(static_cast<v1::SolverKind>(7)); }},
      {"system.coordinates", [](v1::SystemSpec* s) {
         for (int i = 0; i < 3; ++i) s->add_coordinates("extra" + std::to_string(i));
       }},
      // Nothing holds q1 + q2 when the stiffness, damping and stop are gone, and a mean
      // force drives it.
      {"system.forcing.mean", [](v1::SystemSpec* s) {
         s->clear_stiffness();
         s->clear_damping();
         s->clear_clearances();
         s->mutable_forcing()->add_mean(1.0);
         s->mutable_forcing()->add_mean(1.0);
       }},
  };
  for (const Bad& bad : cases) {
    v1::SystemSpec system = TwoDof();
    bad.spoil(&system);
    const Answer answer = Steady(server, system);
    EXPECT_EQ(answer.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << bad.field;
    EXPECT_THAT(BadRequestFields(answer.status), Contains(bad.field))
        << bad.field << ": " << answer.status.error_message();
  }
}

TEST(SystemSteadyState, HoldsTheServersLimits) {
  TestServer server;
  v1::SteadyOptions options;
  options.set_max_periods(2'000'000);  // core allows 10^7, the server 10^6
  const Answer answer = Steady(server, TwoDof(), options);
  EXPECT_EQ(answer.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(BadRequestFields(answer.status), Contains("options.max_periods"));

  grpc::ClientContext context;
  v1::DescribeResponse describe;
  ASSERT_TRUE(server.stub().Describe(&context, v1::DescribeRequest(), &describe).ok());
  EXPECT_EQ(describe.limits().max_system_coordinates(), core::SystemLimits{}.max_coordinates);
  EXPECT_EQ(describe.limits().max_system_clearances(), core::SystemLimits{}.max_clearances);
  EXPECT_EQ(describe.limits().max_system_harmonics(), core::SystemLimits{}.max_harmonics);
}

std::vector<v1::SimulateResponse> SimulateStream(TestServer& server,
                                                const v1::SimulateRequest& request,
                                                grpc::Status* status) {
  grpc::ClientContext context;
  auto reader = server.stub().Simulate(&context, request);
  std::vector<v1::SimulateResponse> messages;
  v1::SimulateResponse message;
  while (reader->Read(&message)) messages.push_back(message);
  *status = reader->Finish();
  return messages;
}

class Collecting final : public core::SystemTrajectorySink {
 public:
  void OnSamples(const core::SystemSampleBlock& b) override {
    t.insert(t.end(), b.t_s.begin(), b.t_s.end());
    q.insert(q.end(), b.q.begin(), b.q.end());
    a.insert(a.end(), b.a.begin(), b.a.end());
    for (const core::ClearanceContact c : b.contact) contact.push_back(static_cast<int>(c));
  }
  void OnClearanceEvent(const core::ClearanceEvent& e) override { events.push_back(e); }
  std::vector<double> t, q, a;
  std::vector<int> contact;
  std::vector<core::ClearanceEvent> events;
};

// The stream is core's run cut into chunks: header (names, key, count), the samples and
// events bit for bit in order, the summary with the final state; channels select columns.
TEST(SystemSimulate, StreamsCoresRunInChunks) {
  TestServer server;
  v1::SimulateRequest request;
  *request.mutable_system() = TwoDof();
  const double period = 2.0 * M_PI / 0.66;
  request.set_t_end_s(12.0 * period);
  request.set_sample_dt_s(period / 40.0);
  request.set_chunk_samples(64);
  grpc::Status status;
  const std::vector<v1::SimulateResponse> messages = SimulateStream(server, request, &status);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_GE(messages.size(), 3u);
  const v1::SimulateHeader& header = messages.front().header();
  EXPECT_THAT(header.system_coordinates(), ::testing::ElementsAre("q1", "q2"));
  EXPECT_THAT(header.system_clearances(), ::testing::ElementsAre("stop"));
  EXPECT_EQ(header.expected_samples(), 12u * 40u + 1u);
  EXPECT_EQ(header.cache_key().size(), 64u);

  core::SystemSimulationOptions options;
  options.t_end_s = request.t_end_s();
  options.sample_dt_s = request.sample_dt_s();
  Collecting expected;
  const core::SystemSimulationSummary summary =
      core::SimulateSystem(FromProto(TwoDof()), options, &expected);
  std::vector<double> t, q, a;
  std::vector<int> contact;
  std::vector<v1::SystemClearanceEvent> events;
  std::uint64_t index = 0;
  for (std::size_t i = 1; i + 1 < messages.size(); ++i) {
    const v1::SimulateChunk& chunk = messages[i].chunk();
    EXPECT_EQ(chunk.first_sample_index(), index);
    EXPECT_LE(chunk.system_samples().t_s_size(), 64);
    index += static_cast<std::uint64_t>(chunk.system_samples().t_s_size());
    t.insert(t.end(), chunk.system_samples().t_s().begin(), chunk.system_samples().t_s().end());
    q.insert(q.end(), chunk.system_samples().q().begin(), chunk.system_samples().q().end());
    a.insert(a.end(), chunk.system_samples().a().begin(), chunk.system_samples().a().end());
    contact.insert(contact.end(), chunk.system_samples().contact().begin(),
                   chunk.system_samples().contact().end());
    events.insert(events.end(), chunk.system_events().begin(), chunk.system_events().end());
  }
  EXPECT_EQ(t, expected.t);
  EXPECT_EQ(q, expected.q);
  EXPECT_EQ(a, expected.a);
  EXPECT_EQ(contact, expected.contact);
  ASSERT_EQ(events.size(), expected.events.size());
  ASSERT_FALSE(events.empty());
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].t_s(), expected.events[i].t_s);
    EXPECT_EQ(events[i].enter(), expected.events[i].transition == core::ContactTransition::kEnter);
    EXPECT_TRUE(events[i].upper());
  }
  const v1::SimulateSummary& last = messages.back().summary();
  EXPECT_EQ(last.outcome(), v1::RUN_OUTCOME_COMPLETED);
  EXPECT_EQ(last.samples(), header.expected_samples());
  ASSERT_EQ(last.final_system_state_size(), 4);
  EXPECT_EQ(last.final_system_state(0), summary.final_q[0]);
  EXPECT_EQ(last.final_system_state(3), summary.final_v[1]);

  // Only q and the contact states, no events.
  request.add_channels(v1::CHANNEL_X);
  request.add_channels(v1::CHANNEL_REGION);
  request.set_omit_events(true);
  const std::vector<v1::SimulateResponse> narrow = SimulateStream(server, request, &status);
  ASSERT_TRUE(status.ok());
  const v1::SystemSampleColumns& columns = narrow[1].chunk().system_samples();
  EXPECT_EQ(columns.q_size(), 2 * columns.t_s_size());
  EXPECT_EQ(columns.contact_size(), columns.t_s_size());
  EXPECT_EQ(columns.v_size(), 0);
  EXPECT_EQ(columns.a_size(), 0);
  for (const v1::SimulateResponse& m : narrow) EXPECT_EQ(m.chunk().system_events_size(), 0);
}

TEST(SystemSimulate, RefusesBadRequestsNamingTheField) {
  TestServer server;
  struct Bad {
    std::string field;
    grpc::StatusCode code;
    void (*spoil)(v1::SimulateRequest*);
  };
  const std::vector<Bad> cases = {
      {"t_end_s", grpc::StatusCode::INVALID_ARGUMENT, [](v1::SimulateRequest* r) { r->set_t_end_s(-1); }},
      {"system.mass", grpc::StatusCode::INVALID_ARGUMENT,
       [](v1::SimulateRequest* r) { r->mutable_system()->mutable_mass(1)->set_values(1, -1.0); }},
      {"system.initial_state.v", grpc::StatusCode::INVALID_ARGUMENT,
       [](v1::SimulateRequest* r) { r->mutable_system()->mutable_initial_state()->add_v(1.0); }},
      {"sample_times_s[1]", grpc::StatusCode::INVALID_ARGUMENT, [](v1::SimulateRequest* r) {
         r->add_sample_times_s(2.0);
         r->add_sample_times_s(1.0);
       }},
      {"sample_dt_s", grpc::StatusCode::RESOURCE_EXHAUSTED,
       [](v1::SimulateRequest* r) { r->set_sample_dt_s(1e-9); }},
      {"t_end_s", grpc::StatusCode::RESOURCE_EXHAUSTED, [](v1::SimulateRequest* r) { r->set_t_end_s(1e12); }},
  };
  for (const Bad& bad : cases) {
    v1::SimulateRequest request;
    *request.mutable_system() = TwoDof();
    request.set_t_end_s(10.0);
    request.set_sample_dt_s(0.5);
    bad.spoil(&request);
    grpc::Status status;
    SimulateStream(server, request, &status);
    EXPECT_EQ(status.error_code(), bad.code) << bad.field << ": " << status.error_message();
    EXPECT_THAT(BadRequestFields(status), Contains(bad.field)) << status.error_message();
  }
}

TEST(SystemSimulate, KeysTheMotionAndNotHowItIsCut) {
  const core::SystemModel system = FromProto(TwoDof());
  core::SystemSimulationOptions options;
  options.t_end_s = 10.0;
  options.sample_dt_s = 0.1;
  const std::string key = SystemSimulationCacheKey(system, options, "");
  core::SystemSimulationOptions cut = options;
  cut.block_size = 7;
  cut.report_events = false;
  EXPECT_EQ(SystemSimulationCacheKey(system, cut, ""), key);
  core::SystemSimulationOptions longer = options;
  longer.t_end_s = 11.0;
  EXPECT_NE(SystemSimulationCacheKey(system, longer, ""), key);
  core::SystemSimulationOptions moved = options;
  moved.initial_q = {0.1, 0.0};
  EXPECT_NE(SystemSimulationCacheKey(system, moved, ""), key);
  core::SystemModel stiffer = system;
  stiffer.clearances[0].stiffness = 101.0;
  EXPECT_NE(SystemSimulationCacheKey(stiffer, options, ""), key);
}

// All 2N exponents, as core computes them, cached; the verdict of this stable orbit.
TEST(SystemLyapunov, AnswersWhatCoreComputesAndCachesIt) {
  TestServer server;
  v1::LyapunovRequest request;
  *request.mutable_system() = TwoDof();
  request.mutable_options()->set_transient_periods(200);
  request.mutable_options()->set_periods(400);
  v1::LyapunovResponse first, second;
  {
    grpc::ClientContext context;
    const grpc::Status status = server.stub().Lyapunov(&context, request, &first);
    ASSERT_TRUE(status.ok()) << status.error_message();
  }
  const v1::AttractorResult& r = first.result();
  ASSERT_EQ(r.outcome(), v1::RUN_OUTCOME_COMPLETED) << r.message();
  EXPECT_EQ(r.verdict(), v1::ATTRACTOR_VERDICT_PERIODIC);
  ASSERT_EQ(r.exponents_size(), 4);
  EXPECT_EQ(r.final_system_state_size(), 4);
  const core::SystemLyapunovResult direct = core::ComputeSystemLyapunov(
      FromProto(request.system()), ToSystemLyapunovOptions(request.options(), request.system()));
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r.exponents(i), direct.exponents[i]);  // bit for bit
  {
    grpc::ClientContext context;
    ASSERT_TRUE(server.stub().Lyapunov(&context, request, &second).ok());
  }
  EXPECT_TRUE(second.cache_hit());
  EXPECT_EQ(second.result().SerializeAsString(), r.SerializeAsString());

  request.mutable_options()->set_periods(3'000'000);  // over the server's 2 * 10^6
  grpc::ClientContext context;
  v1::LyapunovResponse refused;
  const grpc::Status status = server.stub().Lyapunov(&context, request, &refused);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(BadRequestFields(status), Contains("options.periods"));
}

struct ContinueStream {
  grpc::Status status;
  std::vector<v1::ContinueResponse> messages;
};

ContinueStream RunContinue(TestServer& server, const v1::ContinueRequest& request) {
  grpc::ClientContext context;
  ContinueStream out;
  auto reader = server.stub().Continue(&context, request);
  v1::ContinueResponse message;
  while (reader->Read(&message)) out.messages.push_back(message);
  out.status = reader->Finish();
  return out;
}

// The branch as core traces it, point by point, then the summary; no gear-pair header.
TEST(SystemContinue, StreamsCoresBranchAndRefusesAGearPairParameter) {
  TestServer server;
  v1::ContinueRequest request;
  *request.mutable_system() = TwoDof();
  v1::ContinuationOptions* c = request.mutable_continuation();
  c->set_parameter(v1::SWEEP_PARAMETER_FREQUENCY_HZ);
  c->set_start(0.66 / (2.0 * M_PI));
  c->set_stop(0.70 / (2.0 * M_PI));
  c->set_max_points(40);
  const ContinueStream stream = RunContinue(server, request);
  ASSERT_TRUE(stream.status.ok()) << stream.status.error_message();
  ASSERT_GE(stream.messages.size(), 3u);
  EXPECT_TRUE(stream.messages.back().has_summary());
  std::vector<core::SystemBranchPoint> direct;
  core::ContinueSystem(ToSystemContinuationSpec(request), nullptr,
                       [&](const core::SystemBranchPoint& p) { direct.push_back(p); });
  ASSERT_EQ(stream.messages.size(), direct.size() + 1);
  for (std::size_t i = 0; i < direct.size(); ++i) {
    const v1::BranchPoint& point = stream.messages[i].point();
    EXPECT_EQ(point.value(), direct[i].value);
    EXPECT_EQ(point.system_orbit().strobe_state(0), direct[i].orbit.strobe_states.back()[0]);
    EXPECT_FALSE(point.has_orbit());
  }

  c->set_parameter(v1::SWEEP_PARAMETER_LOAD_RATIO);
  const ContinueStream refused = RunContinue(server, request);
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(refused.status), Contains("continuation.parameter"));
  c->set_parameter(v1::SWEEP_PARAMETER_FREQUENCY_HZ);
  c->set_stop(-1.0);  // no system is forced at a negative frequency
  const ContinueStream negative = RunContinue(server, request);
  EXPECT_EQ(negative.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(negative.status), Contains("continuation.stop"));
}

struct SweepStream {
  grpc::Status status;
  std::vector<v1::SweepPoint> points;
};

SweepStream RunSweep(TestServer& server, const v1::SweepRequest& request) {
  grpc::ClientContext context;
  SweepStream out;
  auto reader = server.stub().Sweep(&context, request);
  v1::SweepPoint point;
  while (reader->Read(&point)) out.points.push_back(point);
  out.status = reader->Finish();
  // Points come as the service's workers finish them; `index` says which.
  std::sort(out.points.begin(), out.points.end(),
            [](const v1::SweepPoint& a, const v1::SweepPoint& b) { return a.index() < b.index(); });
  return out;
}

// Forward continuation: each point is the steady state from its predecessor's strobe
// state, as SteadyState computes it from there (the same cache key: hits); a value where
// the system is invalid is a point with its violations; a second axis is refused.
TEST(SystemSweep, EachPointIsTheSteadyStateFromItsNeighbour) {
  TestServer server;
  v1::SweepRequest request;
  *request.mutable_system() = TwoDof();
  request.mutable_inner()->set_parameter(v1::SWEEP_PARAMETER_FREQUENCY_HZ);
  for (const double w : {0.64, 0.65, 0.66, -0.1}) request.mutable_inner()->add_values(w / (2.0 * M_PI));
  request.set_continuation(v1::CONTINUATION_FORWARD);
  const SweepStream sweep = RunSweep(server, request);
  ASSERT_TRUE(sweep.status.ok()) << sweep.status.error_message();
  ASSERT_EQ(sweep.points.size(), 4u);
  v1::SystemSpec from = TwoDof();
  for (int i = 0; i < 3; ++i) {
    const v1::SweepPoint& p = sweep.points[static_cast<std::size_t>(i)];
    ASSERT_TRUE(p.has_system_result()) << i;
    ASSERT_TRUE(p.system_result().converged()) << i;
    from.mutable_forcing()->set_frequency_hz(p.inner_value());
    const Answer steady = Steady(server, from);
    ASSERT_TRUE(steady.status.ok());
    EXPECT_TRUE(steady.response.cache_hit()) << i;  // the sweep stored exactly this
    EXPECT_EQ(steady.response.cache_key(), p.cache_key());
    const auto& z = p.system_result().strobe_state();
    from.mutable_initial_state()->clear_q();
    from.mutable_initial_state()->clear_v();
    for (int j = 0; j < 2; ++j) from.mutable_initial_state()->add_q(z[j]);
    for (int j = 2; j < 4; ++j) from.mutable_initial_state()->add_v(z[j]);
  }
  ASSERT_TRUE(sweep.points[3].has_invalid());
  EXPECT_EQ(sweep.points[3].invalid().violations(0).field(), "system.forcing.frequency_hz");

  // With an outer axis, each inner line is walked from the base start again.
  request.mutable_outer()->set_parameter(v1::SWEEP_PARAMETER_EXCITATION_SCALE);
  request.mutable_outer()->add_values(1.0);
  request.mutable_outer()->add_values(1.0);
  const SweepStream grid = RunSweep(server, request);
  ASSERT_TRUE(grid.status.ok()) << grid.status.error_message();
  ASSERT_EQ(grid.points.size(), 8u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(grid.points[i + 4].cache_key(), sweep.points[i].cache_key()) << i;
    EXPECT_EQ(grid.points[i].cache_key(), sweep.points[i].cache_key()) << i;
  }
}

}  // namespace
}  // namespace gearrattle::server

namespace gearrattle::server {
namespace {

// A parameter named by its path: each point is the SteadyState of the system with that
// value set (the same key, so a cache hit); a value that spoils the system is an invalid
// point; a path that names nothing, or one given beside the enum, is refused whole.
TEST(SystemSweep, VariesAParameterNamedByItsPath) {
  TestServer server;
  v1::SweepRequest request;
  *request.mutable_system() = TwoDof();
  request.mutable_inner()->set_system_parameter("clearances[stop].stiffness");
  for (const double k : {50.0, 100.0, -1.0}) request.mutable_inner()->add_values(k);
  const SweepStream sweep = RunSweep(server, request);
  ASSERT_TRUE(sweep.status.ok()) << sweep.status.error_message();
  ASSERT_EQ(sweep.points.size(), 3u);
  for (int i = 0; i < 2; ++i) {
    const v1::SweepPoint& p = sweep.points[static_cast<std::size_t>(i)];
    ASSERT_TRUE(p.system_result().converged()) << i;
    v1::SystemSpec at = TwoDof();
    at.mutable_clearances(0)->set_stiffness(p.inner_value());
    const Answer steady = Steady(server, at);
    ASSERT_TRUE(steady.status.ok());
    EXPECT_TRUE(steady.response.cache_hit()) << i;
    EXPECT_EQ(steady.response.cache_key(), p.cache_key());
  }
  // The softer stop lets q1 further past it.
  EXPECT_GT(sweep.points[0].system_result().coordinates(0).max(),
            sweep.points[1].system_result().coordinates(0).max());
  ASSERT_TRUE(sweep.points[2].has_invalid());
  EXPECT_EQ(sweep.points[2].invalid().violations(0).field(), "system.clearances[0].stiffness");

  request.mutable_inner()->set_system_parameter("clearances[bump].stiffness");
  SweepStream refused = RunSweep(server, request);
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(refused.status), Contains("inner.system_parameter"));
  request.mutable_inner()->set_system_parameter("stiffness[0][1]");
  request.mutable_inner()->set_parameter(v1::SWEEP_PARAMETER_FREQUENCY_HZ);
  refused = RunSweep(server, request);
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(refused.status), Contains("inner.parameter"));
}

// A basin of attraction: a 2-D sweep over two coordinates' starts. The points, put in
// grid order (index = outer * inner points + inner), are each the SteadyState of the system
// from that start (the same key, so a cache hit); NLvib at W = 0.754 rad/s has two
// attractors, so both kinds of orbit appear. A selection of points keeps their indices;
// continuation over a start and an outer axis over the inner's parameter are refused.
TEST(SystemSweep, ABasinIsASweepOverTwoStarts) {
  TestServer server;
  v1::SweepRequest request;
  *request.mutable_system() = TwoDof();
  request.mutable_system()->mutable_forcing()->set_frequency_hz(0.754 / (2.0 * M_PI));
  request.mutable_inner()->set_system_parameter("initial_state.q[q1]");
  for (const double q : {-1.0, 0.0, 1.0}) request.mutable_inner()->add_values(q);
  request.mutable_outer()->set_system_parameter("initial_state.v[0]");
  for (const double v : {-1.0, 1.0}) request.mutable_outer()->add_values(v);
  const SweepStream sweep = RunSweep(server, request);
  ASSERT_TRUE(sweep.status.ok()) << sweep.status.error_message();
  ASSERT_EQ(sweep.points.size(), 6u);
  std::set<int> multiplicities;
  for (std::size_t i = 0; i < 6; ++i) {
    const v1::SweepPoint& p = sweep.points[i];
    EXPECT_EQ(p.index(), i);
    EXPECT_EQ(p.inner_index(), i % 3);
    EXPECT_EQ(p.outer_index(), i / 3);
    ASSERT_TRUE(p.has_system_result()) << i;
    ASSERT_TRUE(p.system_result().converged()) << i;
    multiplicities.insert(p.system_result().multiplicity());
    v1::SystemSpec from = request.system();
    from.mutable_initial_state()->add_q(p.inner_value());
    from.mutable_initial_state()->add_q(0.0);
    from.mutable_initial_state()->add_v(p.outer_value());
    from.mutable_initial_state()->add_v(0.0);
    const Answer steady = Steady(server, from);
    ASSERT_TRUE(steady.status.ok());
    EXPECT_TRUE(steady.response.cache_hit()) << i;
    EXPECT_EQ(steady.response.cache_key(), p.cache_key());
  }
  EXPECT_EQ(multiplicities, (std::set<int>{1, 2}));  // both attractors reached

  v1::SweepRequest shard = request;
  v1::IndexRange* range = shard.add_points();
  range->set_begin(2);
  range->set_end(5);
  const SweepStream part = RunSweep(server, shard);
  ASSERT_TRUE(part.status.ok()) << part.status.error_message();
  ASSERT_EQ(part.points.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(part.points[i].index(), i + 2);
    EXPECT_EQ(part.points[i].cache_key(), sweep.points[i + 2].cache_key());
  }

  v1::SweepRequest continued = request;
  continued.set_continuation(v1::CONTINUATION_FORWARD);
  SweepStream refused = RunSweep(server, continued);
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(refused.status), Contains("continuation"));
  v1::SweepRequest twice = request;
  twice.mutable_outer()->set_system_parameter("initial_state.q[0]");
  refused = RunSweep(server, twice);
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(refused.status), Contains("outer.system_parameter"));
  v1::SweepRequest outside = request;
  range = outside.add_points();
  range->set_begin(4);
  range->set_end(7);
  refused = RunSweep(server, outside);
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(refused.status), Contains("points[0]"));
}

// A branch in a path-named parameter; an end where the system is not valid is named.
TEST(SystemContinue, FollowsAParameterNamedByItsPath) {
  TestServer server;
  v1::ContinueRequest request;
  *request.mutable_system() = TwoDof();
  v1::ContinuationOptions* c = request.mutable_continuation();
  c->set_system_parameter("clearances[0].upper");
  c->set_start(1.0);
  c->set_stop(1.1);
  core::SystemContinuationSpec spec = ToSystemContinuationSpec(request);
  EXPECT_EQ(core::ToString(spec.parameter), "clearances[0].upper");
  grpc::ClientContext context;
  auto reader = server.stub().Continue(&context, request);
  v1::ContinueResponse message;
  std::size_t points = 0;
  while (reader->Read(&message)) points += message.has_point() ? 1 : 0;
  ASSERT_TRUE(reader->Finish().ok());
  EXPECT_GT(points, 2u);

  c->set_system_parameter("mass[0][0]");
  c->set_start(1.0);
  c->set_stop(-1.0);
  grpc::ClientContext refused_context;
  auto refused = server.stub().Continue(&refused_context, request);
  while (refused->Read(&message)) {
  }
  const grpc::Status status = refused->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(status), Contains("continuation.stop")) << status.error_message();
}

}  // namespace
}  // namespace gearrattle::server

namespace gearrattle::server {
namespace {

// Each value of a system's diagram is the Lyapunov call of its system from the state
// carried to it (the same key: a cache hit), with its strobe states; the strobe states'
// numbers count against the server's limit N times.
TEST(SystemBifurcation, EachValueIsTheLyapunovCallOfItsSystem) {
  TestServer server;
  v1::BifurcationRequest request;
  *request.mutable_system() = TwoDof();
  request.mutable_axis()->set_parameter(v1::SWEEP_PARAMETER_EXCITATION_SCALE);
  request.mutable_axis()->add_values(0.9);
  request.mutable_axis()->add_values(1.0);
  request.mutable_options()->set_transient_periods(600);
  request.mutable_options()->set_periods(100);
  request.mutable_options()->set_strobe_points(2);
  grpc::ClientContext context;
  auto reader = server.stub().Bifurcation(&context, request);
  std::vector<v1::DiagramPoint> points;
  v1::DiagramPoint point;
  while (reader->Read(&point)) points.push_back(point);
  ASSERT_TRUE(reader->Finish().ok());
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].result().system_strobe_states_size(), 2);
  EXPECT_EQ(points[0].result().exponents_size(), 4);

  // The second value: the system scaled by 1.0, started where the first ended.
  v1::LyapunovRequest lyapunov;
  *lyapunov.mutable_system() = TwoDof();
  const auto& z = points[0].result().final_system_state();
  for (int j = 0; j < 2; ++j) lyapunov.mutable_system()->mutable_initial_state()->add_q(z[j]);
  for (int j = 2; j < 4; ++j) lyapunov.mutable_system()->mutable_initial_state()->add_v(z[j]);
  *lyapunov.mutable_options() = request.options();
  lyapunov.mutable_options()->set_max_multiplicity(core::SystemLyapunovOptions{}.max_multiplicity);
  grpc::ClientContext lyapunov_context;
  v1::LyapunovResponse response;
  ASSERT_TRUE(server.stub().Lyapunov(&lyapunov_context, lyapunov, &response).ok());
  EXPECT_TRUE(response.cache_hit());
  EXPECT_EQ(response.cache_key(), points[1].cache_key());

  request.mutable_options()->set_strobe_points(100);  // 100 * N = 200
  request.mutable_options()->set_periods(100);
  ServiceConfig config = TestServer::DefaultConfig();
  config.limits.max_strobe_points = 150;
  TestServer small(config);
  grpc::ClientContext refused_context;
  auto refused = small.stub().Bifurcation(&refused_context, request);
  while (refused->Read(&point)) {
  }
  const grpc::Status status = refused->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(BadRequestFields(status), Contains("options.strobe_points"));
}

}  // namespace
}  // namespace gearrattle::server
