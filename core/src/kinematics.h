// Internal: the state of the motion and its first two derivatives at one instant.
#pragma once

namespace gearrattle::core::internal {

struct Kinematics {
  double x = 0.0;     // m
  double v = 0.0;     // m/s
  double a = 0.0;     // m/s^2
  double jerk = 0.0;  // m/s^3
};

}  // namespace gearrattle::core::internal
