// Internal: the loose gear's excitation as the paper's equation (../shared/DYNAMICS.md,
// docs/rattle.md), and the harmonics shared by every loading form.
#pragma once

#include <string>
#include <vector>

#include "gearrattle/gear_pair.h"
#include "gearrattle/input_error.h"
#include "gearrattle/model.h"

namespace gearrattle::core::internal {

// Appends the harmonics of order >= 2 to model->harmonics (amplitudes times
// newtons_per_unit), recording bad ones under "<path>[i].order/.amplitude/.phase_rad";
// order 1 is the caller's (it is F_p).
void AddHarmonics(const std::vector<HarmonicSpec>& harmonics, const std::string& path,
                  double newtons_per_unit, ViolationCollector* v, Model* model);

// Mass, damping, frequency, F_m, F_p and the harmonics of a loose gear whose pinion (base
// radius rp) turns as `loose` says and whose own base radius is rg. Fields
// "model.loading.loose_gear.*".
void ResolveLooseGear(const GearPairSpec& gear_pair, const LooseGearSpec& loose, double rp,
                      double rg, ViolationCollector* v, Model* model);

}  // namespace gearrattle::core::internal
