// Internal: the switches of a rectangular-wave mesh stiffness over one period of the
// model, side by side. The exact solver ends a contact arc at each switch and restarts
// the closed form with the new stiffness (no saltation: the state is continuous and the
// vector field jumps only in time); CVODE restarts there. Both read the stiffness of a
// piece from here, never by evaluating the wave at a switch time, where rounding could
// pick either level.
#pragma once

#include <vector>

#include "gearrattle/model.h"

namespace gearrattle::core::internal {

class MeshSchedule {
 public:
  // Empty (inactive) unless the model has a rectangular wave.
  explicit MeshSchedule(const Model& model);

  bool active() const { return active_; }
  // The stiffness in contact on side +1 (driving) or -1 (driven) from tau on, tau in
  // [0, T]: the level set by the last switch at or before tau.
  double LevelAt(int side, double tau) const;
  // The first switch on `side` strictly after tau; past the period's last switch, the
  // next period's first plus T.
  double NextSwitch(int side, double tau) const;
  // The switches of both sides strictly inside (tau_begin, tau_end), ascending.
  std::vector<double> SwitchesIn(double tau_begin, double tau_end) const;

 private:
  struct Side {
    std::vector<double> times;  // ascending, in [0, T)
    std::vector<double> after;  // the stiffness from each time on
  };
  const Side& SideOf(int side) const { return sides_[side > 0 ? 0 : 1]; }

  bool active_ = false;
  double period_ = 0.0;
  Side sides_[2];
};

// The wave's cycle fraction in [0, 1) on `side` at time tau of the period.
double MeshCycleFraction(const Model& model, int side, double tau);

}  // namespace gearrattle::core::internal
