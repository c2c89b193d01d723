#include "system_json.h"

#include "params_json.h"

#include <vector>

#include "json_output.h"
#include "result_json.h"
#include "system_file.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

Json ToJson(const google::protobuf::RepeatedField<double>& values) {
  return Json(std::vector<double>(values.begin(), values.end()));
}

Json StatisticsJson(const v1::SolverStatistics& s) {
  return {{"segments", s.segments()},
          {"steps", s.steps()},
          {"rhs_evaluations", s.rhs_evaluations()},
          {"root_returns", s.root_returns()}};
}

Json CoordinateJson(const v1::SystemCoordinateResult& c) {
  Json out = Json::object();
  out["name"] = c.name();
  out["max"] = c.max();
  out["min"] = c.min();
  out["rms"] = c.rms();
  out["fourier_amplitudes"] = ToJson(c.fourier_amplitudes());
  out["velocity_rms"] = c.velocity_rms();
  return out;
}

Json ClearanceJson(const v1::SystemClearanceResult& c) {
  Json out = Json::object();
  out["name"] = c.name();
  out["entries_upper"] = c.entries_upper();
  out["entries_lower"] = c.entries_lower();
  out["contact_fraction_upper"] = c.contact_fraction_upper();
  out["contact_fraction_lower"] = c.contact_fraction_lower();
  out["impact_rate_hz"] = c.impact_rate_hz();
  out["impact_velocity_rms"] = c.impact_velocity_rms();
  out["impact_velocity_max"] = c.impact_velocity_max();
  out["dissipated_power_w"] = c.dissipated_power_w();
  return out;
}

}  // namespace

Json SystemSteadyResultToJson(const v1::SystemSteadyResult& r) {
  Json out = Json::object();
  out["outcome"] = SteadyOutcomeName(r.outcome());
  out["converged"] = r.converged();
  out["message"] = r.message();
  out["periods_to_converge"] = r.periods_to_converge();
  out["multiplicity"] = r.multiplicity();
  out["duration_s"] = r.duration_s();
  out["strobe_state"] = ToJson(r.strobe_state());
  Json cycle = Json::array();
  for (const v1::MatrixRow& state : r.strobe_cycle()) cycle.push_back(ToJson(state.values()));
  out["strobe_cycle"] = std::move(cycle);
  Json multipliers = Json::array();
  for (const v1::FloquetMultiplier& mu : r.floquet_multipliers()) {
    multipliers.push_back(Json::array({mu.re(), mu.im()}));
  }
  out["floquet_multipliers"] = std::move(multipliers);
  out["floquet_log_moduli"] = ToJson(r.floquet_log_moduli());
  out["stable"] = r.stable();
  out["grazing"] = r.grazing();
  out["grazing_margin"] = r.grazing_margin();
  out["input_power_w"] = r.input_power_w();
  out["dissipated_power_w"] = r.dissipated_power_w();
  Json coordinates = Json::array();
  for (const v1::SystemCoordinateResult& c : r.coordinates()) {
    coordinates.push_back(CoordinateJson(c));
  }
  out["coordinates"] = std::move(coordinates);
  Json clearances = Json::array();
  for (const v1::SystemClearanceResult& c : r.clearances()) clearances.push_back(ClearanceJson(c));
  out["clearances"] = std::move(clearances);
  out["statistics"] = StatisticsJson(r.statistics());
  out["wall_time_s"] = r.wall_time_s();
  return out;
}

Json SystemSteadyResponseToJson(const v1::SteadyStateResponse& response,
                                const v1::SystemSpec& system) {
  Json out = SystemSteadyResultToJson(response.system_result());
  out["cache_key"] = response.cache_key();
  out["cache_hit"] = response.cache_hit();
  out["system"] = SystemSpecToJson(system);
  return out;
}

namespace {

// The keys `check` reads a printed result back by (none without params).
void AddKindAndParams(const char* kind, const Json& params, Json* out) {
  if (params.is_null()) return;
  (*out)["kind"] = kind;
  (*out)["params"] = params;
}

}  // namespace

Json SystemSteadyPrinted(const v1::SteadyStateResponse& response,
                         const v1::SteadyStateRequest& request) {
  Json out = SystemSteadyResponseToJson(response, request.system());
  AddKindAndParams(kSystemSteadyKind, RequestParamsJson(request), &out);
  return out;
}

Json SystemOrbitPrinted(const v1::SteadyStateResponse& response, const v1::SystemSpec& system,
                        const Json& params) {
  Json out = SystemSteadyResponseToJson(response, system);
  AddKindAndParams(kSystemOrbitKind, params, &out);
  return out;
}

Json SystemBranchPointToJson(const v1::BranchPoint& point, const std::string& parameter,
                             const Json& params) {
  Json out = Json::object();
  out["index"] = point.index();
  out["value"] = point.value();
  out["parameter"] = parameter;
  out[parameter] = point.value();
  out["event"] = point.event() == v1::BRANCH_EVENT_NONE
                     ? Json(nullptr)
                     : Json(EnumValueName(v1::BranchEvent_descriptor()->FindValueByNumber(point.event())));
  Json orbit = SystemSteadyResultToJson(point.system_orbit());  // alive through the loop
  for (auto& [key, value] : orbit.items()) out[key] = std::move(value);
  if (point.doubled_branch_system_start_size() > 0) {
    out["doubled_branch_start"] = ToJson(point.doubled_branch_system_start());
    out["doubled_branch_value"] = point.doubled_branch_value();
  }
  AddKindAndParams(kSystemContinueKind, params, &out);
  return out;
}

Json SystemSweepPointToJson(const v1::SweepPoint& point, const std::string& parameter,
                            const std::string& outer_parameter, const Json& params) {
  Json out = Json::object();
  AddKindAndParams(kSystemSweepKind, params, &out);
  out["index"] = point.index();
  out["value"] = point.inner_value();
  out["parameter"] = parameter;
  out[parameter] = point.inner_value();
  if (!outer_parameter.empty()) {
    out["outer_index"] = point.outer_index();
    out["outer_value"] = point.outer_value();
    out["outer_parameter"] = outer_parameter;
    out[outer_parameter] = point.outer_value();
  }
  out["valid"] = !point.has_invalid();
  if (point.has_invalid()) {
    out["violations"] = ViolationsJson(point.invalid());
    return out;
  }
  Json orbit = SystemSteadyResultToJson(point.system_result());  // alive through the loop
  for (auto& [key, value] : orbit.items()) out[key] = std::move(value);
  out["cache_key"] = point.cache_key();
  out["cache_hit"] = point.cache_hit();
  return out;
}

Json SystemAttractorToJson(const v1::AttractorResult& r) {
  Json out = Json::object();
  out["outcome"] = RunOutcomeName(r.outcome());
  out["message"] = r.message();
  out["exponents"] = ToJson(r.exponents());
  out["exponent_uncertainty"] = ToJson(r.exponent_uncertainty());
  out["verdict"] = EnumValueName(v1::AttractorVerdict_descriptor()->FindValueByNumber(r.verdict()));
  out["multiplicity"] = r.multiplicity();
  out["periods_averaged"] = r.periods_averaged();
  out["final_state"] = ToJson(r.final_system_state());
  Json strobe = Json::array();
  for (const v1::MatrixRow& row : r.system_strobe_states()) strobe.push_back(ToJson(row.values()));
  out["strobe_states"] = std::move(strobe);
  out["statistics"] = StatisticsJson(r.statistics());
  out["wall_time_s"] = r.wall_time_s();
  return out;
}

Json SystemLyapunovResponseToJson(const v1::LyapunovResponse& response,
                                  const v1::SystemSpec& system, const Json& params) {
  Json out = SystemAttractorToJson(response.result());
  out["cache_key"] = response.cache_key();
  out["cache_hit"] = response.cache_hit();
  out["system"] = SystemSpecToJson(system);
  AddKindAndParams(kSystemLyapunovKind, params, &out);
  return out;
}

Json SystemDiagramPointToJson(const v1::DiagramPoint& point, const std::string& parameter,
                              const Json& params) {
  Json out = Json::object();
  AddKindAndParams(kSystemBifurcationKind, params, &out);
  out["index"] = point.index();
  out["value_index"] = point.value_index();
  out["direction"] = EnumValueName(v1::DiagramDirection_descriptor()->FindValueByNumber(point.direction()));
  out["value"] = point.value();
  out["parameter"] = parameter;
  out[parameter] = point.value();
  out["valid"] = !point.has_invalid();
  if (point.has_invalid()) {
    out["violations"] = ViolationsJson(point.invalid());
    return out;
  }
  out.update(SystemAttractorToJson(point.result()));
  out["cache_key"] = point.cache_key();
  out["cache_hit"] = point.cache_hit();
  return out;
}

}  // namespace gearrattle::cli
