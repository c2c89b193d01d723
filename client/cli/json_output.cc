#include "json_output.h"

#include <algorithm>
#include <cctype>

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

std::string SnakeName(const std::string& enum_name, const std::string& prefix) {
  std::string name = enum_name.rfind(prefix, 0) == 0 ? enum_name.substr(prefix.size()) : enum_name;
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return name.empty() ? "unknown" : name;
}

template <typename Repeated>
Json ToArray(const Repeated& values) {
  Json array = Json::array();
  for (const auto& value : values) array.push_back(value);
  return array;
}

}  // namespace

std::string ImpactStatusName(v1::ImpactStatus status) {
  return SnakeName(v1::ImpactStatus_Name(status), "IMPACT_STATUS_");
}
std::string SteadyOutcomeName(v1::SteadyOutcome outcome) {
  return SnakeName(v1::SteadyOutcome_Name(outcome), "STEADY_OUTCOME_");
}
std::string RunOutcomeName(v1::RunOutcome outcome) {
  return SnakeName(v1::RunOutcome_Name(outcome), "RUN_OUTCOME_");
}
std::string ContactSideName(v1::ContactSide side) {
  return SnakeName(v1::ContactSide_Name(side), "CONTACT_SIDE_");
}

void AddOrbitFields(v1::SteadyOutcome outcome, int periods_to_converge, int multiplicity,
                    const google::protobuf::RepeatedPtrField<v1::StrobePoint>& points,
                    const v1::OrbitMetrics& metrics, Json* out) {
  Json& json = *out;
  json["status"] = ImpactStatusName(metrics.status());
  json["converged"] = outcome == v1::STEADY_OUTCOME_CONVERGED;
  json["outcome"] = SteadyOutcomeName(outcome);
  json["periods_to_converge"] = periods_to_converge;
  json["multiplicity"] = multiplicity;
  json["x_max_m"] = metrics.x_max_m();
  json["x_min_m"] = metrics.x_min_m();
  json["a_max_m_s2"] = metrics.a_max_m_s2();
  json["a_min_m_s2"] = metrics.a_min_m_s2();
  json["x_rms_m"] = metrics.x_rms_m();
  json["a_rms_m_s2"] = metrics.a_rms_m_s2();
  json["entries_driving"] = metrics.entries_driving();
  json["entries_driven"] = metrics.entries_driven();
  json["fraction_driving_contact"] = metrics.fraction_driving_contact();
  json["fraction_free_flight"] = metrics.fraction_free_flight();
  json["fraction_driven_contact"] = metrics.fraction_driven_contact();
  json["peak_damping_force_n"] = metrics.peak_damping_force_n();
  json["peak_stiffness_force_n"] = metrics.peak_stiffness_force_n();
  json["impact_velocities_driving_m_s"] = ToArray(metrics.impact_velocities_driving_m_s());
  json["impact_velocities_driven_m_s"] = ToArray(metrics.impact_velocities_driven_m_s());
  json["orbit_duration_s"] = metrics.duration_s();
  if (points.empty()) {
    json["strobe_x_m"] = nullptr;
    json["strobe_v_m_s"] = nullptr;
  } else {
    json["strobe_x_m"] = points.rbegin()->x_m();
    json["strobe_v_m_s"] = points.rbegin()->v_m_s();
  }
  Json cycle_x = Json::array();
  Json cycle_v = Json::array();
  for (const v1::StrobePoint& point : points) {
    cycle_x.push_back(point.x_m());
    cycle_v.push_back(point.v_m_s());
  }
  json["strobe_cycle_x_m"] = std::move(cycle_x);
  json["strobe_cycle_v_m_s"] = std::move(cycle_v);
}

Json ResolvedModelToJson(const v1::ResolvedModel& model) {
  Json json = Json::object();
  json["mass_kg"] = model.mass_kg();
  json["half_backlash_m"] = model.half_backlash_m();
  json["stiffness_n_per_m"] = model.stiffness_n_per_m();
  json["damping_n_s_per_m"] = model.damping_n_s_per_m();
  json["mean_force_n"] = model.mean_force_n();
  json["force_amplitude_n"] = model.force_amplitude_n();
  json["omega_rad_s"] = model.omega_rad_s();
  json["phase_rad"] = model.phase_rad();
  json["damping"] = model.damping() == v1::DAMPING_LAW_LINEAR ? "linear" : "nonlinear";
  json["natural_frequency_rad_s"] = model.natural_frequency_rad_s();
  json["period_s"] = model.period_s();
  json["load_ratio"] = model.load_ratio();
  json["linear_amplification"] = model.linear_amplification();
  json["pinion_base_radius_m"] = model.pinion_base_radius_m();
  json["gear_base_radius_m"] = model.gear_base_radius_m();
  json["x0_m"] = model.initial_state().x_m();
  json["v0_m_s"] = model.initial_state().v_m_s();
  json["solver"] = model.solver() == v1::SOLVER_KIND_CVODE ? "cvode" : "exact";
  return json;
}

Json StatisticsToJson(const v1::SolverStatistics& statistics) {
  Json json = Json::object();
  json["segments"] = statistics.segments();
  json["steps"] = statistics.steps();
  json["rhs_evaluations"] = statistics.rhs_evaluations();
  json["root_returns"] = statistics.root_returns();
  return json;
}

Json SteadyResponseToJson(const v1::SteadyStateResponse& response, Json params) {
  Json json = Json::object();
  AddOrbitFields(response.outcome(), response.periods_to_converge(), response.multiplicity(),
                 response.poincare_points(), response.metrics(), &json);
  json["message"] = response.message();
  json["cache_key"] = response.cache_key();
  json["cache_hit"] = response.cache_hit();
  json["wall_time_s"] = response.wall_time_s();
  json["resolved"] = ResolvedModelToJson(response.model());
  json["statistics"] = StatisticsToJson(response.statistics());
  json["params"] = std::move(params);
  return json;
}

Json DescribeResponseToJson(const v1::DescribeResponse& response, Json defaults) {
  Json json = Json::object();
  json["server_version"] = response.server_version();
  json["model_version"] = response.model_version();
  json["solver_version"] = response.solver_version();
  json["sundials_version"] = response.sundials_version();
  json["grpc_version"] = response.grpc_version();
  json["build"] = response.build();
  json["cache_backend"] = response.cache_backend();
  const v1::Limits& limits = response.limits();
  json["limits"] = {
      {"max_samples_per_simulation", limits.max_samples_per_simulation()},
      {"max_simulated_time_s", limits.max_simulated_time_s()},
      {"max_sweep_points", limits.max_sweep_points()},
      {"max_periods", limits.max_periods()},
      {"max_samples_per_period", limits.max_samples_per_period()},
      {"max_chunk_samples", limits.max_chunk_samples()},
      {"default_chunk_samples", limits.default_chunk_samples()},
  };
  json["workers"] = response.workers();
  json["queue_capacity"] = response.queue_capacity();
  const v1::SteadyOptions& steady = response.steady_defaults();
  json["steady_defaults"] = {
      {"max_periods", steady.max_periods()},
      {"max_multiplicity", steady.max_multiplicity()},
      {"x_tolerance_m", steady.x_tolerance_m()},
      {"samples_per_period", steady.samples_per_period()},
  };
  json["sweep_parameters"] = ToArray(response.sweep_parameters());
  json["defaults"] = std::move(defaults);
  return json;
}

}  // namespace gearrattle::cli
