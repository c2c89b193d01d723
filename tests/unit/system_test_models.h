// Systems shared by the system engine's tests: the gear pair written as a system (N = 1)
// and NLvib's two-DOF oscillator with a unilateral spring.
#pragma once

#include <cmath>
#include <optional>

#include "gearrattle/model.h"
#include "gearrattle/system.h"

namespace gearrattle::core {

// The gear pair as a system: x the only coordinate, the mesh an element with stops at
// -b and +b; the free-flight damping in C and the rest of c_m in the element.
inline SystemModel GearPairAsSystem(const Model& m) {
  SystemModel s;
  s.coordinates = {"x"};
  s.mass = {{m.mass_kg}};
  const double free_flight = m.DampingIn(Region::kFreeFlight);
  s.damping = {{free_flight}};
  s.clearances = {{"mesh", {1.0}, m.half_backlash_m, -m.half_backlash_m, m.stiffness_n_per_m,
                   m.damping_n_s_per_m - free_flight}};
  s.forcing.frequency_hz = m.omega_rad_s / (2.0 * M_PI);
  s.forcing.mean = {m.mean_force_n};
  s.forcing.harmonics.push_back({1, {m.force_amplitude_n}, {m.phase_rad}});
  for (const ForceHarmonic& h : m.harmonics) {
    s.forcing.harmonics.push_back({h.order, {h.amplitude_n}, {h.phase_rad}});
  }
  return s;
}

// NLvib's two-DOF oscillator with a unilateral spring (its example 03): M = I,
// K = [[1, -1], [-1, 2]], C = 0.03 K, a stop on q1 at 1 of stiffness 100, 0.1 cos(W t) on
// q2. At W = 0.65 rad/s, swept from rest, the orbit touches the stop once a period.
inline SystemModel Nlvib(double w) {
  SystemModel s;
  s.coordinates = {"q1", "q2"};
  s.mass = {{1, 0}, {0, 1}};
  s.stiffness = {{1, -1}, {-1, 2}};
  s.damping = {{0.03, -0.03}, {-0.03, 0.06}};
  s.clearances = {{"stop", {1, 0}, 1.0, std::nullopt, 100.0, 0.0}};
  s.forcing.frequency_hz = w / (2.0 * M_PI);
  s.forcing.harmonics = {{1, {0.0, 0.1}, {0.0, M_PI / 2}}};
  return s;
}

// The two-mesh idler train of examples/systems/idler_train.json (idler and output on
// two backlashes of +-50 um, the input's motion prescribed), forced at `frequency_hz`.
inline SystemModel IdlerTrain(double frequency_hz) {
  SystemModel s;
  s.coordinates = {"idler", "output"};
  s.mass = {{0.111, 0.0}, {0.0, 0.2}};
  s.clearances = {{"input-idler mesh", {-1.0, 0.0}, 50e-6, -50e-6, 1e8, 300.0},
                  {"idler-output mesh", {1.0, -1.0}, 50e-6, -50e-6, 1e8, 300.0}};
  s.forcing.frequency_hz = frequency_hz;
  s.forcing.mean = {0.0, -60.0};
  s.forcing.harmonics = {{1, {-5.55, -10.0}, {0.0, 0.0}}};
  return s;
}

}  // namespace gearrattle::core
