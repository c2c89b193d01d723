// The resolved single-degree-of-freedom model in SI units (paper, eq. 4, with the
// engine-order harmonics of docs/rattle.md):
//
//   m x'' + f_c(x) x' + k f_k(x) = F_m + F_p sin(w t + phi_0) + sum_j F_j sin(j w t + phi_j)
//
// with the dead-zone spring f_k and the damping law f_c described in docs/model.md.
#pragma once

#include <optional>
#include <vector>

#include "gearrattle/gear_pair.h"
#include "gearrattle/types.h"

namespace gearrattle::core {

// F_j sin(j w_b t + phi_j), w_b = Model::BaseFrequency() (w itself unless a mesh wave
// makes the period longer); the paper's F_p term is apart.
struct ForceHarmonic {
  int order = 2;
  double amplitude_n = 0.0;
  double phase_rad = 0.0;
};

// A rectangular-wave mesh stiffness over the mesh cycle, resolved: K2 for the cycle
// fraction [0, epsilon - 1), K1 for [epsilon - 1, 1); the cycle is at the fraction
// (mesh_phase_rad + w_m t) / 2 pi mod 1 at time t on the driving side, and
// (mesh_phase_rad + driven_side_phase_rad + w_m t) / 2 pi on the driven side.
struct MeshStiffnessWave {
  int mesh_cycles = 1;                 // p: mesh cycles per Model::Period()
  double single_pair_n_per_m = 0.0;    // K1
  double double_pair_n_per_m = 0.0;    // K2
  double contact_ratio = 1.5;          // epsilon in (1, 2)
  double mesh_phase_rad = 0.0;
  double driven_side_phase_rad = 0.0;
  // 0: the rectangular wave; n > 0: its Fourier series after n terms (smooth, CVODE).
  int fourier_terms = 0;

  // k_mean = (epsilon - 1) K2 + (2 - epsilon) K1, the mean over a cycle.
  double MeanStiffness() const;
};

struct Model {
  double mass_kg = 0.0;               // m_e, equivalent mass
  double half_backlash_m = 0.0;       // b
  double stiffness_n_per_m = 0.0;     // k_m
  double damping_n_s_per_m = 0.0;     // c_m = 2 zeta sqrt(k_m m_e)
  double mean_force_n = 0.0;          // F_m
  double force_amplitude_n = 0.0;     // F_p > 0
  double omega_rad_s = 0.0;           // w
  double phase_rad = 0.0;             // phi_0
  DampingLaw damping_law = DampingLaw::kNonlinear;
  // Engine orders j >= 2 (distinct, any order of listing); empty for the paper's model.
  std::vector<ForceHarmonic> harmonics;
  // Free-flight damping replacing the law's (0 under GSND, c_m under GSLD).
  std::optional<double> free_flight_damping_n_s_per_m;
  // The forcing's cycles per Period(), q: with a mesh wave whose frequency is p / q times
  // the forcing's, the motion repeats only after the common period q 2 pi / w, and the
  // harmonics' orders count multiples of the base frequency w / q (1 without a wave).
  int forcing_cycles = 1;
  // Time-varying mesh stiffness; unset: the constant stiffness_n_per_m. With a wave,
  // stiffness_n_per_m is its mean k_mean (w_n, c_m and the ratios refer to it).
  std::optional<MeshStiffnessWave> mesh;

  double Period() const;            // T = q 2 pi / w, the period of the whole excitation
  double BaseFrequency() const;     // 2 pi / T = w / q
  double NaturalFrequency() const;  // w_n = sqrt(k / m), rad/s
  double DampingRatio() const;      // zeta = c / (2 sqrt(k m))
  double LoadRatio() const;         // alpha = F_m / F_p
  double FrequencyRatio() const;    // r = w / w_n
  // Linear dynamic amplification H(r) = 1 / sqrt((1 - r^2)^2 + (2 zeta r)^2): in the
  // linear theory contact is never lost iff F_m / F_p > H(r) (non-impact threshold).
  double LinearAmplification() const;

  // Excitation F(t) and its first two time derivatives.
  double Force(double t) const;
  double ForceRate(double t) const;
  double ForceCurvature(double t) const;
  // The highest harmonic order in units of BaseFrequency() (q without extra harmonics).
  int HighestOrder() const;
  // The mesh stiffness acting in a contact region at time tau of the period (the
  // constant stiffness without a wave; 0 in free flight), and its time derivative (0
  // but for the smooth Fourier form).
  double StiffnessIn(Region region, double tau) const;
  double StiffnessRateIn(Region region, double tau) const;
  // Damping coefficient that acts in a region under this model's law.
  double DampingIn(Region region) const;
};

// The resolved inputs of a run, ready for the solvers.
struct ResolvedModel {
  Model model;
  // Geometry derived on the way, reported so users can see what was used.
  double pinion_base_radius_m = 0.0;
  double gear_base_radius_m = 0.0;
};

// Resolves the engineering description to the SI model. Every field is validated and
// all violations are reported together by throwing InvalidInputError (field, value and
// allowed range). Field names are the API's paths ("model.gear_pair.module_mm",
// "model.loading.forces.load_ratio"); a rule on a derived quantity (w / w_n, c_m) names
// the input it comes from and the quantity as FieldViolation::derived.
ResolvedModel ResolveModel(const GearPairSpec& gear_pair, const LoadingSpec& loading,
                           DampingLaw damping_law);

// Validates a model given directly in SI (for callers that bypass the specs). Field
// names are "resolved.<member>", after the API's ResolvedModel.
void ValidateModel(const Model& model);

}  // namespace gearrattle::core
