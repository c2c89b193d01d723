// Internal: resolution of a time-varying mesh stiffness (GearPairSpec::mesh_cycle) into
// the model, in two steps around the resolution of the forces (model.cc).
#pragma once

#include "gearrattle/gear_pair.h"
#include "gearrattle/input_error.h"
#include "gearrattle/model.h"

namespace gearrattle::core::internal {

// The common period is q forcing periods and p mesh cycles; every mesh cycle costs the
// exact solver two arcs per contact phase, and the transient is walked in whole common
// periods, so both are bounded well above the ratios of real gearboxes (the mesh of a
// 25-tooth pinion is 25 shaft orders).
inline constexpr int kMaxForcingCycles = 16;
inline constexpr int kMaxMeshCycles = 256;
inline constexpr int kMaxFourierTerms = 256;

// The contact ratio of a standard spur pair from its geometry (involute teeth,
// addendum coefficient * module, working centre distance), or 0 with the violation
// recorded when the geometry has no contact.
double ContactRatioFromGeometry(const GearPairSpec& g, const MeshCycleSpec& mesh,
                                ViolationCollector* v);

// Before the damping is formed: K1, K2 and epsilon; sets stiffness_n_per_m to k_mean and
// the wave (its mesh_cycles still 1) when K1 != K2.
void ResolveMeshStiffness(const GearPairSpec& g, ViolationCollector* v, Model* m);

// After the forces: the common period of mesh and forcing (f_m / f recognised as p / q),
// the harmonics' orders in units of the base frequency, and the static transmission
// error as the forces m_e (j w_m)^2 E_j sin(j w_m t + phi_j) on the relative
// displacement x - e(t).
void ResolveMeshTiming(const GearPairSpec& g, double forcing_hz, ViolationCollector* v,
                       Model* m);

}  // namespace gearrattle::core::internal
