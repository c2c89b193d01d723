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
  // calls of their own: the forced phasor Z e^(i theta), e^(-sigma s), and the extra
  // harmonics' share of the forced x, v, a and jerk (0 for the paper's model).
  double forced_re = 0.0, forced_im = 0.0, envelope = 0.0;
  double harmonic_forced[4] = {0.0, 0.0, 0.0, 0.0};
};

}  // namespace gearrattle::core::internal
