// A coupled system of N coordinates with clearance elements (docs/systems.md):
//
//   M q'' + C q' + K q + sum_e w_e f_e(w_e . q, w_e . q') = f(t),
//   f_e = k_e (g - u_e) + c_e g' above the upper stop u_e, k_e (g - l_e) + c_e g' below
//   the lower stop l_e, 0 between (g = w_e . q), f(t) = mean + sum_j A_j sin(n_j w t + phi_j).
//
// Units are the user's, consistent (the gear pair in SI is one such system, N = 1).
// Matrices are given row by row; field names in violations are those of the API's
// system message ("system.mass[1].values[0]", "system.clearances[2].upper").
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "gearrattle/input_error.h"

namespace gearrattle::core {

struct ClearanceSpec {
  std::string name;
  std::vector<double> direction;  // w_e, N entries
  std::optional<double> upper;    // u_e
  std::optional<double> lower;    // l_e (< u_e when both are given)
  double stiffness = 0.0;         // k_e > 0
  double damping = 0.0;           // c_e >= 0
};

// A_j sin(order w t + phi_j), per coordinate.
struct SystemHarmonic {
  int order = 1;
  std::vector<double> amplitude;  // N entries
  std::vector<double> phase_rad;  // N entries (empty: all zero)
};

struct SystemForcing {
  double frequency_hz = 0.0;  // f = w / 2 pi in [1e-12, 1e12]: the steady period is k / f
  std::vector<double> mean;   // N entries (empty: all zero)
  std::vector<SystemHarmonic> harmonics;
};

struct SystemModel {
  std::vector<std::string> coordinates;  // names, N of them (N >= 1)
  using Matrix = std::vector<std::vector<double>>;
  Matrix mass;       // symmetric positive definite
  Matrix stiffness;  // symmetric positive semidefinite; empty: zero
  Matrix damping;    // symmetric positive semidefinite; empty: zero
  std::vector<ClearanceSpec> clearances;
  SystemForcing forcing;

  int size() const { return static_cast<int>(coordinates.size()); }
  double Omega() const;   // w = 2 pi f
  double Period() const;  // 2 pi / w
};

// What a system may hold; the service states these limits (and may set lower ones).
struct SystemLimits {
  int max_coordinates = 32;
  int max_clearances = 16;
  int max_harmonics = 16;
  int max_order = 1000;
};

// Throws InvalidInputError naming every bad field: sizes that do not match N, a
// non-finite entry, a matrix that is not symmetric (to 1e-12 of its largest entry), a
// mass not positive definite, a stiffness or damping with a negative eigenvalue, an
// element without a stop or with lower >= upper, k_e <= 0, c_e < 0, a zero direction,
// f <= 0, repeated or non-positive orders, limits exceeded, and a direction that no
// stiffness, damping or element ever reaches while the mean force drives it (it would
// drift: "system.forcing.mean", naming the direction).
void ValidateSystem(const SystemModel& system, const SystemLimits& limits = SystemLimits{});

}  // namespace gearrattle::core
