// SteadyState of a driveline through the service: the answer is core's resolution, solve
// and description (each checked against independent truth in tests/unit/driveline_test.cc)
// bit for bit, its resolved system comes back, a second call is a cache hit with the same
// physical results, and bad drivelines are INVALID_ARGUMENT naming the field.
#include <google/protobuf/util/json_util.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "gearrattle/driveline.h"
#include "gearrattle/system_steady_state.h"
#include "service/test_server.h"
#include "src/conversion.h"

namespace gearrattle::server {
namespace {

using ::testing::Contains;

// examples/drivelines/idler_train.json with a lighter load, so that the meshes rattle
// on a period-1 orbit at 500 rpm; given as the JSON the CLI reads (the message's fields).
v1::DrivelineSpec IdlerTrain() {
  const std::string json = R"({
    "bodies": [
      {"name": "input", "inertia_kg_m2": 2e-3},
      {"name": "idler", "inertia_kg_m2": 4e-4, "drag_torque_nm": 0.05, "viscous_drag_nm_s": 5e-5},
      {"name": "output", "inertia_kg_m2": 1.2e-3, "viscous_drag_nm_s": 1e-4, "load_torque_nm": 0.3}],
    "meshes": [
      {"name": "input-idler", "driver": "input", "driven": "idler", "driver_teeth": 24,
       "driven_teeth": 31, "module_mm": 2.5, "half_backlash_m": 50e-6,
       "mesh_stiffness_n_per_m": 2e8, "damping_ratio": 0.05},
      {"name": "idler-output", "driver": "idler", "driven": "output", "driver_teeth": 31,
       "driven_teeth": 40, "module_mm": 2.5, "half_backlash_m": 50e-6,
       "mesh_stiffness_n_per_m": 2e8, "damping_ratio": 0.05}],
    "excitation": {"body": "input", "speed_rpm": 500, "firing_order": 1,
                   "acceleration_harmonics": [{"order": 1, "amplitude": 800},
                                              {"order": 2, "amplitude": 200}]}})";
  v1::DrivelineSpec spec;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(json, &spec).ok());
  return spec;
}

struct Answer {
  grpc::Status status;
  v1::SteadyStateResponse response;
};

Answer Steady(TestServer& server, const v1::DrivelineSpec& driveline) {
  v1::SteadyStateRequest request;
  *request.mutable_driveline() = driveline;
  grpc::ClientContext context;
  Answer answer;
  answer.status = server.stub().SteadyState(&context, request, &answer.response);
  return answer;
}

TEST(DrivelineSteadyState, AnswersWhatCoreComputesAndCachesIt) {
  TestServer server;
  const v1::DrivelineSpec spec = IdlerTrain();
  const Answer first = Steady(server, spec);
  ASSERT_TRUE(first.status.ok()) << first.status.error_message();
  const v1::SystemSteadyResult& r = first.response.system_result();
  ASSERT_TRUE(r.converged()) << r.message();
  EXPECT_FALSE(first.response.cache_hit());

  const core::DrivelineModel model = FromProto(spec);
  const core::ResolvedDriveline resolved = core::ResolveDriveline(model);
  const core::SystemSteadyResult direct =
      core::SolveSystemSteadyState(resolved.system, ToDrivelineSteadyOptions({}, spec, resolved));
  ASSERT_TRUE(direct.converged());
  const core::DrivelineResult physical = core::DescribeDriveline(model, resolved, direct);
  EXPECT_EQ(first.response.resolved_system().coordinates_size(), 2);
  EXPECT_EQ(first.response.resolved_system().clearances_size(), 2);
  const v1::DrivelineResult& d = first.response.driveline_result();
  ASSERT_EQ(d.contacts_size(), 2);
  int entries = 0;
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(d.contacts(i).name(), physical.contacts[i].name);
    EXPECT_EQ(d.contacts(i).entries_drive(), physical.contacts[i].entries_drive);
    EXPECT_EQ(d.contacts(i).impact_energy_rate_w(), physical.contacts[i].impact_energy_rate_w);
    entries += d.contacts(i).entries_drive() + d.contacts(i).entries_coast();
  }
  EXPECT_GT(entries, 0);  // it rattles
  // Through the cached proto and back: the same bits as core's own.
  EXPECT_EQ(d.input_power_w(), physical.input_power_w);
  EXPECT_EQ(d.dissipated_power_w(), physical.dissipated_power_w);
  ASSERT_EQ(d.bodies_size(), 3);
  EXPECT_EQ(d.bodies(2).orders(0).angle_rad(), physical.bodies[2].orders[0].angle_rad);

  const Answer second = Steady(server, spec);
  ASSERT_TRUE(second.status.ok());
  EXPECT_TRUE(second.response.cache_hit());
  EXPECT_EQ(second.response.cache_key(), first.response.cache_key());
  EXPECT_EQ(second.response.driveline_result().SerializeAsString(), d.SerializeAsString());
}

TEST(DrivelineSteadyState, RefusesBadDrivelinesNamingTheField) {
  TestServer server;
  struct Bad {
    std::string field;
    void (*edit)(v1::DrivelineSpec*);
  };
  const Bad cases[] = {
      {"driveline.meshes[0].driven", [](v1::DrivelineSpec* d) { d->mutable_meshes(0)->set_driven("input"); }},
      {"driveline.bodies[1].inertia_kg_m2", [](v1::DrivelineSpec* d) { d->mutable_bodies(1)->set_inertia_kg_m2(-1); }},
      {"driveline.excitation.body", [](v1::DrivelineSpec* d) { d->mutable_excitation()->set_body("engine"); }},
      {"driveline.bodies[3].name", [](v1::DrivelineSpec* d) { d->add_bodies()->set_name("spare"); }},
      {"driveline.meshes[1].half_backlash_m", [](v1::DrivelineSpec* d) { d->mutable_meshes(1)->set_half_backlash_m(0); }},
  };
  for (const Bad& bad : cases) {
    v1::DrivelineSpec spec = IdlerTrain();
    bad.edit(&spec);
    const Answer answer = Steady(server, spec);
    EXPECT_EQ(answer.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << bad.field;
    EXPECT_THAT(BadRequestFields(answer.status), Contains(bad.field)) << answer.status.error_message();
  }
}

// Lyapunov, Continue and Bifurcation serve a driveline as its resolved system: the same
// answer as the system's own request, bit for bit; a bad driveline is refused naming it.
TEST(DrivelineDynamics, LyapunovAndContinueServeTheResolvedSystem) {
  TestServer server;
  const v1::DrivelineSpec spec = IdlerTrain();
  v1::LyapunovRequest by_driveline;
  *by_driveline.mutable_driveline() = spec;
  by_driveline.mutable_options()->set_transient_periods(100);
  by_driveline.mutable_options()->set_periods(200);
  v1::LyapunovRequest by_system = by_driveline;
  *by_system.mutable_system() = ResolvedSystemSpec(spec, core::SystemLimits{}).system;
  v1::LyapunovResponse a, b;
  grpc::ClientContext ca, cb;
  ASSERT_TRUE(server.stub().Lyapunov(&ca, by_driveline, &a).ok());
  ASSERT_TRUE(server.stub().Lyapunov(&cb, by_system, &b).ok());
  ASSERT_EQ(a.result().exponents_size(), 4);  // 2N of the idler and the output
  EXPECT_EQ(a.result().SerializeAsString(), b.result().SerializeAsString());
  EXPECT_TRUE(b.cache_hit());  // the same key: the same system

  // The branch of the train under its heavier load (the meshes in contact: a smooth orbit
  // the corrector starts from at once), against the same request by its system.
  v1::ContinueRequest branch;
  *branch.mutable_driveline() = spec;
  branch.mutable_driveline()->mutable_bodies(2)->set_load_torque_nm(2.0);
  branch.mutable_continuation()->set_parameter(v1::SWEEP_PARAMETER_EXCITATION_SCALE);
  branch.mutable_continuation()->set_start(1.0);
  branch.mutable_continuation()->set_stop(0.9);
  branch.mutable_continuation()->set_max_points(5);
  grpc::ClientContext cc;
  auto reader = server.stub().Continue(&cc, branch);
  v1::ContinueResponse message;
  std::vector<std::string> points;
  while (reader->Read(&message)) {
    if (message.has_point()) points.push_back(message.point().SerializeAsString());
  }
  ASSERT_TRUE(reader->Finish().ok());
  EXPECT_GE(points.size(), 2u);
  v1::ContinueRequest by_its_system = branch;
  v1::ContinueRequest resolved = WithResolvedSystem(branch, core::SystemLimits{});
  *by_its_system.mutable_system() = resolved.system();
  *by_its_system.mutable_options() = resolved.options();  // the driveline's strobe tolerance
  grpc::ClientContext cs;
  auto again = server.stub().Continue(&cs, by_its_system);
  std::vector<std::string> same;
  while (again->Read(&message)) {
    if (message.has_point()) same.push_back(message.point().SerializeAsString());
  }
  ASSERT_TRUE(again->Finish().ok());
  EXPECT_EQ(same, points);

  v1::LyapunovRequest bad = by_driveline;
  bad.mutable_driveline()->mutable_excitation()->set_body("engine");
  v1::LyapunovResponse refused;
  grpc::ClientContext cr;
  const grpc::Status status = server.stub().Lyapunov(&cr, bad, &refused);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(status), Contains("driveline.excitation.body"));
}

}  // namespace
}  // namespace gearrattle::server
