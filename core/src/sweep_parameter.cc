#include "gearrattle/sweep_parameter.h"

#include <array>
#include <cmath>
#include <utility>

namespace gearrattle::core {
namespace {

constexpr std::array<std::pair<std::string_view, SweepParameter>, 25> kParameters{{
    {"load_ratio", SweepParameter::kLoadRatio},
    {"mean_force_n", SweepParameter::kMeanForce},
    {"force_amplitude_n", SweepParameter::kForceAmplitude},
    {"frequency_hz", SweepParameter::kFrequencyHz},
    {"phase_rad", SweepParameter::kPhase},
    {"mesh_stiffness_n_per_m", SweepParameter::kMeshStiffness},
    {"damping_ratio", SweepParameter::kDampingRatio},
    {"half_backlash_m", SweepParameter::kHalfBacklash},
    {"module_mm", SweepParameter::kModule},
    {"pressure_angle_deg", SweepParameter::kPressureAngle},
    {"pinion_inertia_kg_m2", SweepParameter::kPinionInertia},
    {"gear_inertia_kg_m2", SweepParameter::kGearInertia},
    {"pinion_teeth", SweepParameter::kPinionTeeth},
    {"gear_teeth", SweepParameter::kGearTeeth},
    {"x0_m", SweepParameter::kInitialX},
    {"v0_m_s", SweepParameter::kInitialV},
    {"driving_mean_nm", SweepParameter::kDrivingMeanTorque},
    {"driving_amplitude_nm", SweepParameter::kDrivingTorqueAmplitude},
    {"load_mean_nm", SweepParameter::kLoadMeanTorque},
    {"load_amplitude_nm", SweepParameter::kLoadTorqueAmplitude},
    {"free_flight_damping_n_s_per_m", SweepParameter::kFreeFlightDamping},
    {"shaft_speed_rpm", SweepParameter::kShaftSpeed},
    {"excitation_scale", SweepParameter::kExcitationScale},
    {"drag_torque_nm", SweepParameter::kDragTorque},
    {"viscous_drag_nm_s", SweepParameter::kViscousDrag},
}};

constexpr std::array<SweepParameter, kParameters.size()> AllInOrder() {
  std::array<SweepParameter, kParameters.size()> all{};
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = kParameters[i].second;
  return all;
}
constexpr std::array<SweepParameter, kParameters.size()> kAll = AllInOrder();

TorqueLoading& Torques(LoadingSpec* loading) {
  if (!loading->torques) loading->torques = TorqueLoading{};
  return *loading->torques;
}

LooseGearSpec& LooseGear(LoadingSpec* loading) {
  if (!loading->loose_gear) loading->loose_gear = LooseGearSpec{};
  return *loading->loose_gear;
}

int RoundedTeeth(double value) { return static_cast<int>(std::lround(value)); }

}  // namespace

std::span<const SweepParameter> AllSweepParameters() { return kAll; }

std::string_view ToString(SweepParameter parameter) {
  for (const auto& [name, value] : kParameters) {
    if (value == parameter) return name;
  }
  return "unknown";
}

std::optional<SweepParameter> SweepParameterFromString(std::string_view text) {
  for (const auto& [name, value] : kParameters) {
    if (name == text) return value;
  }
  return std::nullopt;
}

ParameterGroup GroupOf(SweepParameter p) {
  switch (p) {
    case SweepParameter::kLoadRatio:
    case SweepParameter::kMeanForce:
    case SweepParameter::kForceAmplitude: return ParameterGroup::kForces;
    case SweepParameter::kDrivingMeanTorque:
    case SweepParameter::kDrivingTorqueAmplitude:
    case SweepParameter::kLoadMeanTorque:
    case SweepParameter::kLoadTorqueAmplitude: return ParameterGroup::kTorques;
    case SweepParameter::kInitialX:
    case SweepParameter::kInitialV: return ParameterGroup::kInitialState;
    case SweepParameter::kShaftSpeed:
    case SweepParameter::kExcitationScale:
    case SweepParameter::kDragTorque:
    case SweepParameter::kViscousDrag: return ParameterGroup::kLooseGear;
    default: return ParameterGroup::kOther;
  }
}

std::optional<std::string> FormConflict(SweepParameter p, const LoadingSpec& l) {
  const ParameterGroup group = GroupOf(p);
  const bool torques = l.torques.has_value(), loose = l.loose_gear.has_value();
  if (group == ParameterGroup::kForces && (torques || loose)) {
    return std::string("a parameter other than a force when the loading is given as ") +
           (torques ? "torques" : "a loose gear");
  }
  if (group == ParameterGroup::kTorques && !torques) {
    return std::string("a parameter other than a torque when the loading is given as ") +
           (loose ? "a loose gear" : "forces");
  }
  if (group == ParameterGroup::kLooseGear && !loose) {
    return std::string("a parameter of the loose gear only when the loading is one (it is "
                       "given as ") + (torques ? "torques)" : "forces)");
  }
  if (loose && (p == SweepParameter::kFrequencyHz || p == SweepParameter::kPhase)) {
    return std::string("shaft_speed_rpm for a loose gear (its frequency and phases come from "
                       "the shaft speed and the harmonics)");
  }
  return std::nullopt;
}

bool IsIntegerParameter(SweepParameter p) {
  return p == SweepParameter::kPinionTeeth || p == SweepParameter::kGearTeeth;
}

void ApplySweepValue(SweepParameter parameter, double value, ModelInputSpecs* specs) {
  GearPairSpec& g = specs->gear_pair;
  LoadingSpec& l = specs->loading;
  switch (parameter) {
    case SweepParameter::kLoadRatio:
      l.load_ratio = value;
      l.force_amplitude_n.reset();
      break;
    case SweepParameter::kMeanForce: l.mean_force_n = value; break;
    case SweepParameter::kForceAmplitude:
      l.force_amplitude_n = value;
      l.load_ratio.reset();
      break;
    case SweepParameter::kFrequencyHz: l.frequency_hz = value; break;
    case SweepParameter::kPhase: l.phase_rad = value; break;
    case SweepParameter::kMeshStiffness: g.mesh_stiffness_n_per_m = value; break;
    case SweepParameter::kDampingRatio: g.damping_ratio = value; break;
    case SweepParameter::kHalfBacklash: g.half_backlash_m = value; break;
    case SweepParameter::kModule: g.module_mm = value; break;
    case SweepParameter::kPressureAngle: g.pressure_angle_deg = value; break;
    case SweepParameter::kPinionInertia: g.pinion_inertia_kg_m2 = value; break;
    case SweepParameter::kGearInertia: g.gear_inertia_kg_m2 = value; break;
    case SweepParameter::kPinionTeeth: g.pinion_teeth = RoundedTeeth(value); break;
    case SweepParameter::kGearTeeth: g.gear_teeth = RoundedTeeth(value); break;
    case SweepParameter::kInitialX: specs->initial_state.x_m = value; break;
    case SweepParameter::kInitialV: specs->initial_state.v_m_s = value; break;
    case SweepParameter::kDrivingMeanTorque: Torques(&l).driving_mean_nm = value; break;
    case SweepParameter::kDrivingTorqueAmplitude: Torques(&l).driving_amplitude_nm = value; break;
    case SweepParameter::kLoadMeanTorque: Torques(&l).load_mean_nm = value; break;
    case SweepParameter::kLoadTorqueAmplitude: Torques(&l).load_amplitude_nm = value; break;
    case SweepParameter::kFreeFlightDamping: g.free_flight_damping_n_s_per_m = value; break;
    case SweepParameter::kShaftSpeed: LooseGear(&l).shaft_speed_rpm = value; break;
    case SweepParameter::kExcitationScale: LooseGear(&l).excitation_scale = value; break;
    case SweepParameter::kDragTorque: LooseGear(&l).drag_torque_nm = value; break;
    case SweepParameter::kViscousDrag: LooseGear(&l).viscous_drag_nm_s = value; break;
  }
}

}  // namespace gearrattle::core
