// User-facing description of the gear pair and its loading, in engineering units.
// Plain data with the paper's values (and ours, where the paper is silent) as
// defaults; ResolveModel() in model.h turns them into the SI model and validates.
#pragma once

#include <optional>
#include <vector>

#include "gearrattle/types.h"

namespace gearrattle::core {

// Paper, Table 1, plus the module, which the table leaves out (our choice: 2 mm).
struct GearPairSpec {
  int pinion_teeth = 25;
  int gear_teeth = 46;
  double module_mm = 2.0;                  // ours: missing from the paper's table
  double pressure_angle_deg = 20.0;
  double pinion_inertia_kg_m2 = 1.39e-4;
  double gear_inertia_kg_m2 = 1.63e-4;
  double half_backlash_m = 50e-6;          // b; the total backlash is 2b
  double mesh_stiffness_n_per_m = 1e8;     // k_m
  double damping_ratio = 0.05;             // zeta, ours: not stated in the paper
  // Damping in free flight, replacing what the damping law sets there (0 under GSND,
  // c_m under GSLD): a viscous drag on the gears, say. N s / m on x'.
  std::optional<double> free_flight_damping_n_s_per_m;
};

// One harmonic of the excitation, F_j sin(j w t + phi_j) (or for a loose gear the
// pinion's angular acceleration A_j sin(j w t + phi_j)).
struct HarmonicSpec {
  int order = 2;            // j >= 1 (1 replaces the paper's F_p term)
  double amplitude = 0.0;   // N (forces and torques forms) or rad/s^2 (loose gear)
  double phase_rad = 0.0;   // phi_j
};

// A loose (unloaded) gear on the gear side, driven through the backlash by the pinion,
// whose shaft turns at shaft_speed_rpm with an angular-acceleration fluctuation of
// harmonics of the base frequency f = firing_order * rpm / 60 (engine orders). The
// loose gear's inertia is the gear pair's gear_inertia_kg_m2; the pinion's motion is
// prescribed (its inertia does not enter). Drag holds the gear against the teeth:
//   m = J_g / R_g^2,  F_m = (T_drag + c_d W_g) / R_g,  W_g = W_p R_p / R_g,
//   F_j = m R_p A_j (plus the viscous drag's share of the speed fluctuation),
//   damping c_m + c_d / R_g^2 in contact, law's + c_d / R_g^2 in free flight
// (../shared/DYNAMICS.md; docs/rattle.md).
struct LooseGearSpec {
  double shaft_speed_rpm = 800.0;        // pinion shaft
  double firing_order = 2.0;             // base frequency = order * rpm / 60
  std::vector<HarmonicSpec> acceleration_harmonics;  // A_j, rad/s^2 (empty: not excited)
  double excitation_scale = 1.0;         // multiplies every A_j (rattle maps)
  double drag_torque_nm = 0.05;          // T_drag > 0 holds the gear on its driving flank
  double viscous_drag_nm_s = 0.0;        // c_d, N m s / rad
};

// The four torques of the paper's eq. 2: T_e(t) = T_em + T_ep sin(w t + phi_0) on the
// pinion (driving) and T_d(t) = T_dm + T_dp sin(w t + phi_0) on the gear (load).
struct TorqueLoading {
  double driving_mean_nm = 0.0;       // T_em
  double driving_amplitude_nm = 0.0;  // T_ep
  double load_mean_nm = 0.0;          // T_dm
  double load_amplitude_nm = 0.0;     // T_dp
};

// How the excitation is given. Exactly one of the three forms applies:
//  - mean force plus load ratio alpha = F_m / F_p (the paper's form; alpha != 0),
//  - mean force plus the amplitude F_p itself (so that F_m = 0 is expressible),
//  - the four torques (eq. 5 and 6 give F_m and F_p).
struct LoadingSpec {
  double mean_force_n = 600.0;                   // F_m; negative loads the coast side
  std::optional<double> load_ratio;              // alpha; default 0.5 if nothing else given
  std::optional<double> force_amplitude_n;       // F_p
  std::optional<TorqueLoading> torques;          // replaces mean_force_n and the above
  std::optional<LooseGearSpec> loose_gear;       // replaces all the above and frequency_hz
  double frequency_hz = 20.0;                    // ours: see docs/model.md
  double phase_rad = 0.0;                        // phi_0
  // Extra harmonics of the forces and torques forms, F_j in N; order 1 replaces F_p
  // (and phi_0 with its phase), when no load ratio or amplitude is given.
  std::vector<HarmonicSpec> harmonics;
};

inline constexpr double kDefaultLoadRatio = 0.5;

}  // namespace gearrattle::core
