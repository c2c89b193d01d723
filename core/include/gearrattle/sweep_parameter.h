// The model inputs a sweep (or a continuation) can vary, and how a value is applied to
// the input specs. Names are those of the API's SweepParameter values without their
// prefix, lower case ("mesh_stiffness_n_per_m").
#pragma once

#include <optional>
#include <string>
#include <span>
#include <string_view>

#include "gearrattle/gear_pair.h"
#include "gearrattle/trajectory.h"

namespace gearrattle::core {

enum class SweepParameter {
  kLoadRatio,               // alpha
  kMeanForce,               // F_m
  kForceAmplitude,          // F_p
  kFrequencyHz,
  kPhase,                   // phi_0
  kMeshStiffness,           // k_m
  kDampingRatio,            // zeta
  kHalfBacklash,            // b
  kModule,
  kPressureAngle,
  kPinionInertia,
  kGearInertia,
  kPinionTeeth,             // values must be integers
  kGearTeeth,
  kInitialX,                // x(0)
  kInitialV,                // x'(0)
  kDrivingMeanTorque,       // T_em
  kDrivingTorqueAmplitude,  // T_ep
  kLoadMeanTorque,          // T_dm
  kLoadTorqueAmplitude,     // T_dp
  kFreeFlightDamping,       // c_f
  kShaftSpeed,              // the loose gear's: rpm of the pinion shaft
  kExcitationScale,         //   a factor on every acceleration harmonic
  kDragTorque,              //   T_drag
  kViscousDrag,             //   c_d
};

// Every parameter, in the order above.
std::span<const SweepParameter> AllSweepParameters();
std::string_view ToString(SweepParameter parameter);
std::optional<SweepParameter> SweepParameterFromString(std::string_view text);

// Which part of the inputs a parameter belongs to: the mean force and the amplitude
// exist only when the loading is given as forces, the torques only when it is given as
// torques, and the initial state is what continuation replaces.
enum class ParameterGroup { kForces, kTorques, kLooseGear, kInitialState, kOther };
ParameterGroup GroupOf(SweepParameter parameter);
// Why `parameter` does not apply to the loading's form (a force with torques, a torque
// or the frequency with a loose gear, ...), as a requirement to report; nullopt when it
// does.
std::optional<std::string> FormConflict(SweepParameter parameter, const LoadingSpec& loading);
bool IsIntegerParameter(SweepParameter parameter);  // the numbers of teeth

// The inputs one point of a sweep is computed from.
struct ModelInputSpecs {
  GearPairSpec gear_pair;
  LoadingSpec loading;
  State initial_state;
};

// Sets one parameter. The load ratio and the force amplitude are the two forms of one
// input: setting one clears the other. A torque starts the torques from zero when the
// loading had none. Teeth values are rounded to the nearest integer (the plan has
// checked they are integers).
void ApplySweepValue(SweepParameter parameter, double value, ModelInputSpecs* specs);

}  // namespace gearrattle::core
