// The Gearbox RPC in process: each gear's result is core's steady state bit for bit and
// shared with SteadyState through the cache, either way round; the totals add up the
// gears; a gear the model rejects is streamed with its violations while the others are
// solved; malformed or oversized requests are rejected whole, naming the field.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "gearrattle/orbit_metrics.h"
#include "gearrattle/steady_state.h"
#include "service/test_server.h"

namespace gearrattle::server {
namespace {

using ::testing::Contains;

struct GearboxStream {
  grpc::Status status;
  std::vector<v1::GearResult> gears;
  std::vector<v1::GearboxTotal> totals;
};

GearboxStream RunGearbox(v1::GearRattle::Stub& stub, const v1::GearboxRequest& request) {
  grpc::ClientContext context;
  GearboxStream out;
  auto reader = stub.Gearbox(&context, request);
  v1::GearboxResponse message;
  while (reader->Read(&message)) {
    if (message.has_gear()) out.gears.push_back(message.gear());
    if (message.has_total()) {
      EXPECT_TRUE(out.totals.empty()) << "the totals come once, last";
      out.totals.push_back(message.total());
    }
  }
  out.status = reader->Finish();
  return out;
}

// A loose gear on the default pair: 800 rpm, one order-1 harmonic of `acceleration`.
v1::ModelSpec LooseGear(double acceleration, double drag, int gear_teeth) {
  v1::ModelSpec spec;
  spec.mutable_gear_pair()->set_gear_teeth(gear_teeth);
  spec.mutable_gear_pair()->set_damping_ratio(0.2);
  v1::LooseGear* loose = spec.mutable_loading()->mutable_loose_gear();
  v1::Harmonic* h = loose->add_acceleration_harmonics();
  h->set_order(1);
  h->set_amplitude(acceleration);
  loose->set_drag_torque_nm(drag);
  return spec;
}

core::Model CoreLooseGear(double acceleration, double drag, int gear_teeth) {
  core::GearPairSpec gear;
  gear.gear_teeth = gear_teeth;
  gear.damping_ratio = 0.2;
  core::LoadingSpec loading;
  core::LooseGearSpec loose;
  loose.acceleration_harmonics = {{1, acceleration, 0.0}};
  loose.drag_torque_nm = drag;
  loading.loose_gear = loose;
  return core::ResolveModel(gear, loading, core::DampingLaw::kNonlinear).model;
}

v1::GearboxRequest ThreeGears() {
  v1::GearboxRequest request;
  const struct { const char* name; double a; double drag; int teeth; } gears[] = {
      {"first", 800.0, 0.05, 46}, {"second", 1200.0, 0.08, 40}, {"held", 50.0, 0.2, 46}};
  for (const auto& g : gears) {
    v1::GearboxGear* gear = request.add_gears();
    gear->set_name(g.name);
    *gear->mutable_model() = LooseGear(g.a, g.drag, g.teeth);
  }
  return request;
}

TEST(GearboxRpc, StreamsEveryGearWithCoresSteadyStateThenTheTotals) {
  TestServer server;
  const GearboxStream stream = RunGearbox(server.stub(), ThreeGears());
  ASSERT_TRUE(stream.status.ok()) << stream.status.error_message();
  ASSERT_EQ(stream.gears.size(), 3u);
  ASSERT_EQ(stream.totals.size(), 1u);
  const double inputs[][3] = {{800.0, 0.05, 46}, {1200.0, 0.08, 40}, {50.0, 0.2, 46}};
  std::set<std::uint64_t> seen;
  core::OrbitMetrics by_index[3];
  for (const v1::GearResult& gear : stream.gears) {
    SCOPED_TRACE(gear.name());
    seen.insert(gear.index());
    ASSERT_LT(gear.index(), 3u);
    ASSERT_TRUE(gear.has_result());
    const double* in = inputs[gear.index()];
    const core::SteadyStateResult expected = core::SolveSteadyState(
        CoreLooseGear(in[0], in[1], static_cast<int>(in[2])), core::SteadyStateOptions{});
    ASSERT_TRUE(expected.converged());
    EXPECT_EQ(gear.result().strobe().x_m(), expected.poincare_points.back().x_m);  // bit for bit
    EXPECT_EQ(gear.result().metrics().impact_energy_rate_w(), expected.metrics.impact_energy_rate_w);
    EXPECT_EQ(gear.result().metrics().rattle_index(), expected.metrics.rattle_index);
    by_index[gear.index()] = expected.metrics;
  }
  EXPECT_EQ(seen.size(), 3u);
  double energy = 0.0, rate = 0.0, input = 0.0;
  for (const core::OrbitMetrics& m : by_index) {
    energy += m.impact_energy_rate_w;
    rate = rate + m.impact_rate_driving_hz + m.impact_rate_driven_hz;  // as the server adds
    input += m.input_power_w;
  }
  const v1::GearboxTotal& total = stream.totals[0];
  EXPECT_EQ(total.gears(), 3u);
  EXPECT_EQ(total.included(), 3u);
  EXPECT_EQ(total.converged(), 3u);
  // Summed in the request's order of the gears, whichever finished first: bit for bit.
  EXPECT_EQ(total.impact_energy_rate_w(), energy);
  EXPECT_EQ(total.impact_rate_hz(), rate);
  EXPECT_EQ(total.input_power_w(), input);
  EXPECT_DOUBLE_EQ(total.rattle_index(), core::RattleIndex(total.impact_energy_rate_w()));
  // The held gear (50 rad/s^2 against 0.2 N m) does not rattle, the others do; the louder
  // of those two is named.
  for (const v1::GearResult& gear : stream.gears) {
    if (gear.name() == "held") {
      EXPECT_EQ(gear.result().metrics().rattle_index(), 0.0);
    } else {
      EXPECT_GT(gear.result().metrics().rattle_index(), 0.0) << gear.name();
    }
  }
  EXPECT_TRUE(total.loudest_gear() == "first" || total.loudest_gear() == "second");
}

TEST(GearboxRpc, SharesTheSteadyStateCacheWithSteadyState) {
  TestServer server;
  v1::SteadyStateRequest steady;
  *steady.mutable_model() = LooseGear(800.0, 0.05, 46);
  v1::SteadyStateResponse response;
  grpc::ClientContext context;
  ASSERT_TRUE(server.stub().SteadyState(&context, steady, &response).ok());
  const GearboxStream stream = RunGearbox(server.stub(), ThreeGears());
  ASSERT_TRUE(stream.status.ok());
  for (const v1::GearResult& gear : stream.gears) {
    if (gear.name() != "first") continue;
    EXPECT_EQ(gear.cache_key(), response.cache_key());
    EXPECT_TRUE(gear.cache_hit());
    EXPECT_EQ(gear.result().strobe().x_m(), response.result().strobe().x_m());
  }
  const GearboxStream again = RunGearbox(server.stub(), ThreeGears());
  for (const v1::GearResult& gear : again.gears) EXPECT_TRUE(gear.cache_hit()) << gear.name();
}

// The other way round: a gear solved first leaves a whole result in the cache, so that a
// SteadyState hit on it still answers the orbit's samples and envelopes (the gears had
// been stored without their samples).
TEST(GearboxRpc, AGearCachedFirstServesSteadyStateWithItsOrbit) {
  TestServer server;
  const GearboxStream stream = RunGearbox(server.stub(), ThreeGears());
  ASSERT_TRUE(stream.status.ok());
  v1::SteadyStateRequest steady;
  *steady.mutable_model() = LooseGear(800.0, 0.05, 46);
  steady.set_include_orbit(true);
  v1::SteadyStateResponse response;
  grpc::ClientContext context;
  ASSERT_TRUE(server.stub().SteadyState(&context, steady, &response).ok());
  EXPECT_TRUE(response.cache_hit());
  EXPECT_EQ(response.orbit().samples().t_s_size(),
            response.result().multiplicity() * 2048 + 1);  // the default samples per period
  EXPECT_GT(response.orbit().x_envelope_size(), 0);
}

TEST(GearboxRpc, StreamsARejectedGearWithItsViolationsAndSolvesTheOthers) {
  TestServer server;
  v1::GearboxRequest request = ThreeGears();
  request.mutable_gears(1)->mutable_model()->mutable_loading()->mutable_loose_gear()
      ->set_shaft_speed_rpm(-5.0);
  const GearboxStream stream = RunGearbox(server.stub(), request);
  ASSERT_TRUE(stream.status.ok()) << stream.status.error_message();
  ASSERT_EQ(stream.gears.size(), 3u);
  for (const v1::GearResult& gear : stream.gears) {
    if (gear.index() == 1) {
      ASSERT_TRUE(gear.has_invalid());
      EXPECT_EQ(gear.invalid().violations(0).field(), "model.loading.loose_gear.shaft_speed_rpm");
    } else {
      EXPECT_TRUE(gear.has_result());
    }
  }
  EXPECT_EQ(stream.totals.at(0).included(), 2u);
}

TEST(GearboxRpc, RejectsAnEmptyOverLongOrAmbiguousRequestNamingTheField) {
  TestServer server;
  const GearboxStream empty = RunGearbox(server.stub(), v1::GearboxRequest{});
  EXPECT_EQ(empty.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(empty.status), Contains("gears"));

  v1::GearboxRequest twins = ThreeGears();
  twins.mutable_gears(2)->set_name("first");
  const GearboxStream duplicate = RunGearbox(server.stub(), twins);
  EXPECT_EQ(duplicate.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(duplicate.status), Contains("gears[2].name"));

  v1::GearboxRequest unknown = ThreeGears();
  unknown.mutable_gears(0)->mutable_model()->set_damping(static_cast<v1::DampingLaw>(42));
  const GearboxStream bad_enum = RunGearbox(server.stub(), unknown);
  EXPECT_EQ(bad_enum.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(BadRequestFields(bad_enum.status), Contains("gears[0].model.damping"));

  v1::GearboxRequest many;
  for (int i = 0; i < 16; ++i) *many.add_gears() = ThreeGears().gears(0);
  const GearboxStream too_many = RunGearbox(server.stub(), many);
  EXPECT_EQ(too_many.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(BadRequestFields(too_many.status), Contains("gears"));

  v1::GearboxRequest options = ThreeGears();
  options.mutable_options()->set_max_periods(0);
  const GearboxStream bad_options = RunGearbox(server.stub(), options);
  EXPECT_EQ(bad_options.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
}

}  // namespace
}  // namespace gearrattle::server
