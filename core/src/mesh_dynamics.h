// Internal: the equation of motion as a right-hand side, region by region, for the
// numerical (CVODE) solver:
//
//   x'' = (F(tau) - c_region x' - k f_k(x)) / m,   F(tau) = F_m + F_p sin(w tau + phi_0)
//   plus the engine-order harmonics sum_j F_j sin(j w tau + phi_j).
//
// This is the extension point of the numerical path. The time-varying mesh stiffness
// k(tau) lives here (the static transmission error is one of the model's forces: it
// enters the relative displacement x - e as -m e''), and any other excitation changes
// the physics here and only here: the CVODE propagator reads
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

  // The mesh stiffness in `region` at tau: the model's (constant or smooth wave), or the
  // levels frozen for the piece between two switches of a rectangular wave (the
  // integrator restarts at each switch; evaluating the wave right at one could pick the
  // level of the neighbouring piece).
  double Stiffness(double tau, Region region) const {
    const int side = SideSign(region);
    if (side == 0) return 0.0;
    if (frozen_) return frozen_levels_[side > 0 ? 0 : 1];
    return model_.StiffnessIn(region, tau);
  }
  void FreezeStiffness(double driving, double driven) {
    frozen_ = true;
    frozen_levels_[0] = driving;
    frozen_levels_[1] = driven;
  }

  // x'' in `region`.
  double Acceleration(double tau, double x, double v, Region region) const {
    const double spring = region == Region::kFreeFlight
                              ? 0.0
                              : Stiffness(tau, region) * SpringDisplacement(x, region);
    return (Force(tau) - model_.DampingIn(region) * v - spring) / model_.mass_kg;
  }

  // x''' in `region`, the time derivative of Acceleration() along the motion (f_k' is 1
  // in contact and 0 in free flight, so the velocity enters through the spring, and a
  // smooth stiffness wave adds k'(tau) f_k).
  double Jerk(double tau, double x, double v, Region region) const {
    const double a = Acceleration(tau, x, v, region);
    double spring_rate = 0.0;
    if (region != Region::kFreeFlight) {
      spring_rate = Stiffness(tau, region) * v;
      if (!frozen_) {
        spring_rate += model_.StiffnessRateIn(region, tau) * SpringDisplacement(x, region);
      }
    }
    return (ForceRate(tau) - model_.DampingIn(region) * a - spring_rate) / model_.mass_kg;
  }

  // Partial derivatives of Acceleration() with respect to x and v (the Jacobian of the
  // first-order system [x' = v, v' = a] is [[0, 1], [da/dx, da/dv]]).
  double AccelerationPerDisplacement(double tau, Region region) const {
    return region == Region::kFreeFlight ? 0.0 : -Stiffness(tau, region) / model_.mass_kg;
  }
  double AccelerationPerVelocity(double /*tau*/, Region region) const {
    return -model_.DampingIn(region) / model_.mass_kg;
  }

  const Model& model() const { return model_; }

 private:
  Model model_;
  bool frozen_ = false;
  double frozen_levels_[2] = {0.0, 0.0};  // driving, driven
};

}  // namespace gearrattle::core::internal
