// User-facing description of the gear pair and its loading, in engineering units.
// Plain data with the paper's values (and ours, where the paper is silent) as
// defaults; ResolveModel() in model.h turns them into the SI model and validates.
#pragma once

#include <optional>
#include <vector>

#include "gearrattle/types.h"

namespace gearrattle::core {

// One harmonic of an excitation, F_j sin(j w t + phi_j) (or for a loose gear the
// pinion's angular acceleration A_j sin(j w t + phi_j), or for the static transmission
// error E_j sin(j w_m t + phi_j) in metres).
struct HarmonicSpec {
  int order = 2;            // j >= 1 (1 replaces the paper's F_p term)
  double amplitude = 0.0;   // N (forces and torques forms), rad/s^2 (loose gear), m (STE)
  double phase_rad = 0.0;   // phi_j
};

// A mesh stiffness that varies over the mesh cycle as tooth pairs come in and out of
// contact (docs/mesh-stiffness.md): K2 (two pairs) for the fraction epsilon - 1 of each
// cycle, from the cycle's start, K1 (one pair) for the rest; the mesh cycle is at the
// fraction mesh_phase_rad / 2 pi at t = 0. The damping stays c_m = 2 zeta sqrt(k_mean
// m_e), k_mean = (epsilon - 1) K2 + (2 - epsilon) K1. The steady state is periodic over
// the common period of mesh and forcing, so f_m / f must be a ratio p / q of small
// integers.
struct MeshCycleSpec {
  double mesh_frequency_hz = 0.0;                          // f_m, required
  std::optional<double> contact_ratio;                     // epsilon; default from geometry
  std::optional<double> single_tooth_stiffness_n_per_m;    // K1; default k_m
  std::optional<double> double_tooth_stiffness_n_per_m;    // K2; default k_m
  double mesh_phase_rad = 0.0;
  // Shift of the stiffness wave while the teeth touch on the driven side (back-side
  // contact meets other tooth pairs: Guo and Parker 2014), rad of the mesh cycle.
  double driven_side_phase_rad = 0.0;
  // For the contact ratio from the geometry: addendum h_a = coefficient * module, and
  // the working centre distance (default the standard (z_p + z_g) m / 2).
  double addendum_coefficient = 1.0;
  std::optional<double> centre_distance_mm;
  // Static transmission error e(t) = sum_j E_j sin(j w_m t + phi_j), E_j in m.
  std::vector<HarmonicSpec> transmission_error_harmonics;
  // 0: the rectangular wave (exact and CVODE); n > 0: its Fourier series truncated
  // after n terms, a smooth stiffness (CVODE only: it has no closed form).
  int fourier_terms = 0;
};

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
  // Time-varying mesh stiffness; unset: the constant k_m of the paper.
  std::optional<MeshCycleSpec> mesh_cycle;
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
