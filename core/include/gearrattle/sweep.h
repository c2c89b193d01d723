// Parameter sweeps: 1-D or 2-D grids of steady states over any model input, on a pool
// of threads, with results that do not depend on the thread count.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "gearrattle/cancellation.h"
#include "gearrattle/gear_pair.h"
#include "gearrattle/steady_state.h"

namespace gearrattle::core {

enum class SweepParameter {
  kLoadRatio,          // loading.load_ratio (alpha)
  kMeanForce,          // loading.mean_force_n
  kForceAmplitude,     // loading.force_amplitude_n
  kFrequencyHz,        // loading.frequency_hz
  kPhase,              // loading.phase_rad
  kMeshStiffness,      // gear_pair.mesh_stiffness_n_per_m
  kDampingRatio,       // gear_pair.damping_ratio
  kHalfBacklash,       // gear_pair.half_backlash_m
  kModule,             // gear_pair.module_mm
  kPressureAngle,      // gear_pair.pressure_angle_deg
  kPinionInertia,      // gear_pair.pinion_inertia_kg_m2
  kGearInertia,        // gear_pair.gear_inertia_kg_m2
  kPinionTeeth,        // gear_pair.pinion_teeth (values rounded to integers)
  kGearTeeth,          // gear_pair.gear_teeth
};
std::string_view ToString(SweepParameter parameter);
std::optional<SweepParameter> SweepParameterFromString(std::string_view text);

struct SweepAxis {
  SweepParameter parameter = SweepParameter::kLoadRatio;
  std::vector<double> values;
  // Evenly spaced values from..to inclusive (steps >= 1 points; steps == 1 gives from).
  static SweepAxis Linear(SweepParameter parameter, double from, double to, int steps);
};

enum class ContinuationDirection { kNone, kForward, kBackward };

struct SweepSpec {
  GearPairSpec gear_pair;
  LoadingSpec loading;
  DampingLaw damping_law = DampingLaw::kNonlinear;
  SweepAxis inner;                 // varies fastest
  std::optional<SweepAxis> outer;  // second dimension for 2-D grids
  SteadyStateOptions steady;

  // kForward/kBackward: each point of the inner axis starts from the steady state of
  // its neighbour (previous/next index), so that hysteresis shows. Points along one
  // inner line then run in order; lines of a 2-D grid run in parallel.
  ContinuationDirection continuation = ContinuationDirection::kNone;
  int threads = 1;
};

struct SweepPoint {
  std::size_t index = 0;  // outer_index * inner.size() + inner_index
  std::size_t inner_index = 0;
  std::size_t outer_index = 0;
  double inner_value = 0.0;
  double outer_value = 0.0;
  bool valid = true;          // false when this point's inputs were rejected
  std::string error;          // why, when !valid
  SteadyStateResult result;   // orbit samples dropped unless keep_orbit_samples
};

struct SweepSummary {
  std::vector<SweepPoint> points;  // in index order
  bool cancelled = false;
  double wall_time_s = 0.0;
};

// Invoked once per finished point, from worker threads, possibly out of index order;
// calls are serialized by the sweep.
using SweepCallback = std::function<void(const SweepPoint&)>;

// Throws InvalidInputError if the spec itself is malformed (empty axis, bad options).
// Per-point resolution errors are reported in the point (valid = false).
SweepSummary RunSweep(const SweepSpec& spec, const CancellationToken* cancel = nullptr,
                      const SweepCallback& on_point = {});

// Applies one parameter value to copies of the specs (the sweep's building block).
void ApplySweepValue(SweepParameter parameter, double value, GearPairSpec* gear_pair,
                     LoadingSpec* loading);

}  // namespace gearrattle::core
