// libFuzzer target: arbitrary bytes as a Simulate, SteadyState (of a gear pair or a coupled
// system) or Sweep request, through
// the server's conversion, core's validation, the limits and the cache key, in the order
// the calls' Prepare steps use them (server/src/*_call.cc).
//
// Input layout: byte 0 picks the request type (mod 3), the rest is the serialized
// message. Bytes that do not parse are skipped (protobuf's parser is not ours to fuzz).
//
// What must hold for every input:
//  - the only exceptions are core::InvalidInputError and ServiceError(kLimit), the
//    latter naming the field and mapped to RESOURCE_EXHAUSTED with a BadRequest;
//  - an InvalidInputError has at least one violation, each with a field and a
//    requirement, and becomes INVALID_ARGUMENT with a BadRequest naming each field by
//    its proto path in the request;
//  - an accepted request resolves to a model with finite, positive parameters, and its
//    expected sample count is within the limit that accepted it.
// Anything else aborts, which libFuzzer reports with the input that caused it.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <set>
#include <string>
#include <string_view>

#include <google/protobuf/stubs/logging.h>

#include "cache/cache_key.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "gearrattle/input_error.h"
#include "gearrattle/model.h"
#include "gearrattle/simulate.h"
#include "gearrattle/sweep_plan.h"
#include "gearrattle/system.h"
#include "gearrattle/system_steady_state.h"
#include "gearrattle/v1/gearrattle.pb.h"
#include "src/conversion.h"
#include "src/limits.h"
#include "src/status.h"

namespace {

namespace core = gearrattle::core;
namespace server = gearrattle::server;
namespace v1 = gearrattle::v1;

// Sweep points resolved per input: enough to meet every axis value kind, few enough
// that a 10^5-point sweep does not turn one input into seconds of work.
constexpr std::size_t kMaxSweepPointsChecked = 64;

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "fuzz_request_validation: %s\n", what.c_str());
  std::abort();
}

void Require(bool condition, const std::string& what) {
  if (!condition) Fail(what);
}

// A proto path into one of the three requests: its first name is a top-level field
// (a core name such as "x_tolerance_m" that escaped the renaming would leave the
// client looking for a field that does not exist).
bool IsRequestFieldPath(const std::string& field) {
  static const std::set<std::string, std::less<>> kTopLevel = {
      "model",   "t_end_s",       "sample_dt_s", "sample_times_s", "channels", "omit_events",
      "chunk_samples", "options", "include_orbit", "inner", "outer", "continuation", "points",
      "system", "ramp_to_frequency_hz"};
  const std::size_t end = field.find_first_of(".[");
  return kTopLevel.count(std::string_view(field).substr(0, end)) == 1;
}

// The status the client would see must be INVALID_ARGUMENT with a BadRequest whose
// violations each name a field: a bare message would leave the caller guessing.
void CheckRejection(const core::InvalidInputError& error) {
  Require(!error.violations().empty(), "InvalidInputError without violations");
  for (const core::FieldViolation& v : error.violations()) {
    Require(!v.field.empty(), "violation without a field: " + v.Describe());
    Require(!v.requirement.empty(), "violation without a requirement: " + v.Describe());
  }
  const grpc::Status status = server::ToGrpcStatus(std::make_exception_ptr(error));
  Require(status.error_code() == grpc::StatusCode::INVALID_ARGUMENT,
          "InvalidInputError mapped to code " + std::to_string(status.error_code()));
  google::rpc::Status details;
  Require(details.ParseFromString(status.error_details()), "status details do not parse");
  Require(details.details_size() == 1, "expected one packed detail");
  google::rpc::BadRequest bad_request;
  Require(details.details(0).UnpackTo(&bad_request), "detail is not a BadRequest");
  Require(bad_request.field_violations_size() ==
              static_cast<int>(error.violations().size()),
          "BadRequest lost violations");
  for (const auto& v : bad_request.field_violations()) {
    Require(IsRequestFieldPath(v.field()), "BadRequest field is not a request field: '" +
                                               v.field() + "'");
  }
}

void CheckResolvedModel(const core::Model& m) {
  const double positive[] = {m.mass_kg, m.half_backlash_m, m.stiffness_n_per_m,
                             m.force_amplitude_n, m.omega_rad_s};
  for (double value : positive) {
    Require(std::isfinite(value) && value > 0.0, "accepted model has a bad parameter");
  }
  Require(std::isfinite(m.damping_n_s_per_m) && m.damping_n_s_per_m >= 0.0,
          "accepted model has bad damping");
  Require(std::isfinite(m.mean_force_n) && std::isfinite(m.phase_rad),
          "accepted model has a non-finite force or phase");
  Require(std::isfinite(m.Period()) && std::isfinite(m.LinearAmplification()),
          "accepted model has a non-finite derived quantity");
}

void CheckSimulate(const v1::SimulateRequest& request, const server::ServiceLimits& limits) {
  const server::ResolvedInputs resolved = server::ResolveModelSpec(request.model());
  const core::SimulationOptions options =
      server::ToSimulationOptions(request, resolved.inputs, limits.default_chunk_samples);
  server::ToChannelSelection(request.channels());
  core::ValidateSimulation(resolved.resolved.model, options);
  const std::uint64_t expected = core::CountSamples(options);
  server::CheckSimulationLimits(resolved.resolved.model, options, expected, limits);
  CheckResolvedModel(resolved.resolved.model);
  Require(expected <= limits.max_samples_per_simulation, "limit passed an oversized run");
  server::SimulationCacheKey(resolved.resolved.model, options, "");
}

// The system call's path (system_steady_state_call.cc): conversion, the system checked
// under the server's limits, the options, the limits, the key.
void CheckSystemSteady(const v1::SteadyStateRequest& request, const server::ServiceLimits& limits) {
  const core::SystemModel system = server::FromProto(request.system());
  const core::SystemSteadyOptions options =
      server::ToSystemSteadyOptions(request.options(), request.system());
  core::ValidateSystem(system, limits.system);
  core::ViolationCollector violations;
  options.CheckInto(&violations, system.size());
  violations.ThrowIfAny();
  server::CheckSystemSteadyLimits(options, limits);
  Require(system.size() >= 1 && system.size() <= limits.system.max_coordinates,
          "accepted system has " + std::to_string(system.size()) + " coordinates");
  Require(std::isfinite(system.Period()) && system.Period() > 0.0,
          "accepted system has a bad period");
  Require(std::isfinite(core::SystemLengthScale(system)), "accepted system has no length scale");
  server::SystemSteadyStateCacheKey(system, options, "");
}

void CheckSteady(const v1::SteadyStateRequest& request, const server::ServiceLimits& limits) {
  if (request.has_system()) {
    CheckSystemSteady(request, limits);
    return;
  }
  const server::ResolvedInputs resolved = server::ResolveModelSpec(request.model());
  const core::SteadyStateOptions options =
      server::ToSteadyStateOptions(request.options(), resolved.inputs);
  core::ValidateSteadyState(resolved.resolved.model, options);
  server::CheckSteadyLimits(options, limits);
  CheckResolvedModel(resolved.resolved.model);
  server::SteadyStateCacheKey(resolved.resolved.model, options, "");
}

// The server's path (sweep_call.cc): the spec, the limit on the grid counted before it
// is built, the plan, then every point's inputs.
void CheckSweep(const v1::SweepRequest& request, const server::ServiceLimits& limits) {
  const server::ModelInputs base = server::FromProto(request.model());
  const core::SweepSpec spec = server::ToSweepSpec(request, base);
  server::CheckSweepLimits(spec, limits);
  const core::SweepPlan plan(spec);
  server::CheckSteadyLimits(plan.spec().steady, limits);
  Require(plan.grid_size() <= limits.max_sweep_points, "limit passed an oversized grid");

  // Points resolve one by one; a bad value makes that point invalid, not the call.
  std::size_t checked = 0;
  for (const core::SweepWorkItem& item : plan.work()) {
    for (std::size_t i = item.inner_begin; i < item.inner_end && checked < kMaxSweepPointsChecked;
         ++i, ++checked) {
      const core::SweepPointInputs point = plan.Point(item.outer_index, i, item.start);
      try {
        const core::ResolvedModel resolved =
            core::ResolveModel(point.gear_pair, point.loading, point.damping_law);
        CheckResolvedModel(resolved.model);
        core::ValidateSteadyState(resolved.model, point.steady);
        server::SteadyStateCacheKey(resolved.model, point.steady, "");
      } catch (const core::InvalidInputError& error) {
        CheckRejection(error);
      }
    }
  }
}

template <typename Message, typename Check>
void Run(const std::uint8_t* data, std::size_t size, const server::ServiceLimits& limits,
         Check check) {
  Message request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return;
  try {
    check(request, limits);
  } catch (const core::InvalidInputError& error) {
    CheckRejection(error);
  } catch (const server::ServiceError& error) {
    Require(error.kind() == server::ServiceError::Kind::kLimit,
            std::string("unexpected ServiceError: ") + error.what());
    Require(IsRequestFieldPath(error.violation().field),
            std::string("limit without a request field: ") + error.what());
    const grpc::Status status = server::ToGrpcStatus(std::current_exception());
    Require(status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED,
            "a limit mapped to code " + std::to_string(status.error_code()));
    Require(!status.error_details().empty(), "a limit's status carries no BadRequest");
  }
  // Any other exception escapes and aborts the run: that is a finding.
}

}  // namespace

// Bytes that are not UTF-8 in a string field make protobuf log an error per input: noise
// that drowns libFuzzer's own output. The parse still fails and the input is skipped.
extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const server::ServiceLimits limits;  // the server's defaults
  switch (data[0] % 3) {
    case 0: Run<v1::SimulateRequest>(data + 1, size - 1, limits, CheckSimulate); break;
    case 1: Run<v1::SteadyStateRequest>(data + 1, size - 1, limits, CheckSteady); break;
    default: Run<v1::SweepRequest>(data + 1, size - 1, limits, CheckSweep); break;
  }
  return 0;
}
