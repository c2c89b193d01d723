// What a driveline's sweep varies, by its path in the driveline (docs/drivelines.md):
//   "speed_rpm", "excitation_scale"                       the excitation's
//   "bodies[I].drag_torque_nm|viscous_drag_nm_s|load_torque_nm|drive_torque_nm|inertia_kg_m2"
//   "couplings[I].stiffness_nm_per_rad|damping_nm_s_per_rad"
//   "couplings[I].drive_stages[J].knee_rad|stiffness_nm_per_rad|damping_nm_s_per_rad"
//   (and coast_stages[J])
//   "meshes[I].half_backlash_m|mesh_stiffness_n_per_m|damping_ratio"
// with I an index or the part's name, J a stage's index. Each point's driveline is the
// base with the value set, resolved as any other (a value it rejects is that point's).
#pragma once

#include <string>
#include <string_view>

#include "gearrattle/driveline.h"

namespace gearrattle::core {

class DrivelineParameter {
 public:
  // Throws InvalidInputError naming `field` with the forms accepted, or an index or name
  // that is not in the driveline.
  static DrivelineParameter Parse(std::string_view path, const DrivelineModel& driveline,
                                  const std::string& field);

  // The driveline with the value set.
  DrivelineModel At(const DrivelineModel& base, double value) const;
  // The canonical path (indices for names: "bodies[3].drag_torque_nm").
  const std::string& path() const { return path_; }
  bool operator==(const DrivelineParameter& other) const { return path_ == other.path_; }

 private:
  enum class Part { kExcitation, kBody, kCoupling, kDriveStage, kCoastStage, kMesh };
  Part part_ = Part::kExcitation;
  int index_ = 0, stage_ = 0;
  std::string member_;
  std::string path_;
};

}  // namespace gearrattle::core
