// A request's "params" object, as the dynamics commands print it and check reads it back:
// the inputs under their canonical keys, the command's own arguments under their proto
// names, and the same request again when read.
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <string>

#include "cli/errors.h"
#include "cli/gearbox_file.h"
#include "cli/params_json.h"
#include "gearrattle/v1/gearrattle.pb.h"

namespace gearrattle::cli {
namespace {

namespace v1 = gearrattle::v1;
using google::protobuf::util::MessageDifferencer;

template <typename Request>
Request Read(const Json& params) {
  Request request;
  RequestFromParamsJson(params, &request, "params");
  return request;
}

template <typename Request>
void ExpectRoundTrip(const Json& params) {
  const Request request = Read<Request>(params);
  const Json written = RequestParamsJson(request);
  const Request again = Read<Request>(written);
  EXPECT_TRUE(MessageDifferencer::Equals(request, again))
      << request.DebugString() << "\nagainst\n" << again.DebugString();
  EXPECT_EQ(RequestParamsJson(again), written);
}

TEST(RequestParams, AContinuationReadsBackAsTheSameRequest) {
  ExpectRoundTrip<v1::ContinueRequest>(Json::parse(R"({
      "damping": "linear", "alpha": 5, "half-backlash-um": 50,
      "continuation": {"parameter": "frequency_hz", "start": 2000, "stop": 9000,
                       "max_points": 50, "initial_step": 0.01}})"));
  const Json written = RequestParamsJson(Read<v1::ContinueRequest>(Json::parse(R"({"alpha": 5,
      "continuation": {"parameter": "frequency_hz", "start": 2000, "stop": 9000}})")));
  EXPECT_EQ(written["load_ratio"], 5.0);  // the canonical key, whatever name was given
  EXPECT_EQ(written["continuation"],
            Json::parse(R"({"parameter": "frequency_hz", "start": 2000.0, "stop": 9000.0})"));
}

TEST(RequestParams, ADiagramAndALyapunovRunKeepTheirOptionsAndArguments) {
  ExpectRoundTrip<v1::BifurcationRequest>(Json::parse(R"({
      "load_ratio": 0.3, "frequency_hz": 1000, "periods": 500, "strobe_points": 6,
      "axis": {"parameter": "load_ratio", "values": [0.2, 0.3]}, "direction": "both"})"));
  ExpectRoundTrip<v1::LyapunovRequest>(Json::parse(R"({
      "load_ratio": 0.3, "frequency_hz": 1000, "periods": 10000, "transient_periods": 1000})"));
  ExpectRoundTrip<v1::PeriodicOrbitRequest>(Json::parse(R"({
      "load_ratio": 0.5, "x0_m": 5.6e-05, "shooting_tolerance": 1e-12})"));
}

TEST(RequestParams, AGearboxFileReadsBackAsTheSameRequest) {
  const v1::GearboxRequest request = GearboxRequestFromJson(Json::parse(R"({
      "common": {"shaft_speed_rpm": 800, "firing_order": 2,
                 "acceleration_harmonic": ["1:500:0", "2:120:0.6"], "max_periods": 400},
      "gears": [{"name": "1st", "gear_inertia": 1.2e-3, "drag_torque": 0.1},
                {"name": "reverse idler", "gear_inertia": 1.5e-4, "half_backlash_m": 8e-5}]})"),
                                                            "gearbox");
  const Json file = GearboxFileJson(request);
  EXPECT_EQ(file["common"], Json::parse(R"({"max_periods": 400})"));
  EXPECT_EQ(file["gears"][1]["name"], "reverse idler");
  const v1::GearboxRequest again = GearboxRequestFromJson(file, "again");
  EXPECT_TRUE(MessageDifferencer::Equals(request, again))
      << request.DebugString() << "\nagainst\n" << again.DebugString();
}

// The message of the UsageError reading `params` as a `Request` throws.
template <typename Request>
std::string ReadError(const std::string& params) {
  try {
    static_cast<void>(Read<Request>(Json::parse(params)));
  } catch (const UsageError& error) {
    return error.what();
  }
  return "";
}

TEST(RequestParams, AKeyOfAnotherCommandIsUnknownAndTheKnownOnesAreListed) {
  // periods is the lyapunov command's, not continue's.
  const std::string error = ReadError<v1::ContinueRequest>(R"({"periods": 5})");
  EXPECT_NE(error.find("params.periods: unknown parameter"), std::string::npos) << error;
  EXPECT_NE(error.find(" continuation"), std::string::npos) << error;
  EXPECT_NE(ReadError<v1::ContinueRequest>(R"({"continuation": {"parameter": "nonsense"}})")
                .find("params.continuation.parameter"),
            std::string::npos);
  EXPECT_NE(ReadError<v1::BifurcationRequest>(R"({"axis": {"values": "0.3"}})")
                .find("params.axis.values must be a list"),
            std::string::npos);
}

}  // namespace
}  // namespace gearrattle::cli
