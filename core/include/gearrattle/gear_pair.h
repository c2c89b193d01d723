// User-facing description of the gear pair and its loading, in engineering units.
// Plain data with the paper's values (and ours, where the paper is silent) as
// defaults; ResolveModel() in model.h turns them into the SI model and validates.
#pragma once

#include <optional>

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
  double frequency_hz = 20.0;                    // ours: see docs/model.md
  double phase_rad = 0.0;                        // phi_0
};

inline constexpr double kDefaultLoadRatio = 0.5;

}  // namespace gearrattle::core
