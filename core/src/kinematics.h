// Internal: the state of the motion and its derivatives up to the fourth at one instant
// (each searched function's slope is the next one).
#pragma once

namespace gearrattle::core::internal {

struct Kinematics {
  double x = 0.0;     // m
  double v = 0.0;     // m/s
  double a = 0.0;     // m/s^2
  double jerk = 0.0;  // m/s^3
  double snap = 0.0;  // m/s^4
  // Contact only, for the horizons and bounds of ContactMotion without transcendental
  // calls of their own: the forced phasor Z e^(i theta) and e^(-sigma s).
  double forced_re = 0.0, forced_im = 0.0, envelope = 0.0;
};

}  // namespace gearrattle::core::internal
