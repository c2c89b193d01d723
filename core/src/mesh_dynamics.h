// Internal: the equation of motion as a right-hand side, region by region, for the
// numerical (CVODE) solver:
//
//   x'' = (F(tau) - c_region x' - k f_k(x)) / m,   F(tau) = F_m + F_p sin(w tau + phi_0)
//   plus the engine-order harmonics sum_j F_j sin(j w tau + phi_j).
//
// This is the extension point of the numerical path. A time-varying mesh stiffness
// k(tau), a static transmission error e(tau) (f_k(x - e) in place of f_k(x)) or any
// other excitation changes the physics here and only here: the CVODE propagator reads
// the acceleration, its time derivative and its partial derivatives from this class and
// knows nothing of the forces, and the event logic (region switches at x = +-b, turning
// points) does not depend on them. Keep Jerk() and the partial derivatives consistent
// with Acceleration() when extending it: the root functions for the extrema of a and
// the Newton iteration of BDF use them.
//
// The region is an argument, not a function of x: at x = +-b the region depends on the
// direction of travel (see PhaseState), and the integrator must keep using the region
// it is in until an event switches it, even if x overshoots the boundary by an ulp.
//
// Pure C++: nothing here knows about SUNDIALS.
#pragma once

#include <cmath>

#include "gearrattle/model.h"
#include "gearrattle/types.h"

namespace gearrattle::core::internal {

class MeshDynamics {
 public:
  explicit MeshDynamics(const Model& model) : model_(model) {}

  // Excitation F(tau) and its rate dF/dtau; tau is the time inside the forcing period.
  double Force(double tau) const { return model_.Force(tau); }
  double ForceRate(double tau) const { return model_.ForceRate(tau); }

  // Dead-zone spring displacement f_k, evaluated for the region the motion is in:
  // zero in free flight, x -+ b in contact on the driving / driven side.
  double SpringDisplacement(double x, Region region) const {
    return x - SideSign(region) * model_.half_backlash_m;
  }

  // x'' in `region`.
  double Acceleration(double tau, double x, double v, Region region) const {
    const double spring = region == Region::kFreeFlight
                              ? 0.0
                              : model_.stiffness_n_per_m * SpringDisplacement(x, region);
    return (Force(tau) - model_.DampingIn(region) * v - spring) / model_.mass_kg;
  }

  // x''' in `region`, the time derivative of Acceleration() along the motion (f_k' is 1
  // in contact and 0 in free flight, so the velocity enters only through the spring).
  double Jerk(double tau, double x, double v, Region region) const {
    const double a = Acceleration(tau, x, v, region);
    const double spring_rate = region == Region::kFreeFlight ? 0.0 : model_.stiffness_n_per_m * v;
    return (ForceRate(tau) - model_.DampingIn(region) * a - spring_rate) / model_.mass_kg;
  }

  // Partial derivatives of Acceleration() with respect to x and v (the Jacobian of the
  // first-order system [x' = v, v' = a] is [[0, 1], [da/dx, da/dv]]).
  double AccelerationPerDisplacement(double /*tau*/, Region region) const {
    return region == Region::kFreeFlight ? 0.0 : -model_.stiffness_n_per_m / model_.mass_kg;
  }
  double AccelerationPerVelocity(double /*tau*/, Region region) const {
    return -model_.DampingIn(region) / model_.mass_kg;
  }

  const Model& model() const { return model_; }

 private:
  Model model_;
};

}  // namespace gearrattle::core::internal
