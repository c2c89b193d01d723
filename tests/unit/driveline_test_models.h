// Drivelines shared by the driveline tests: the three of examples/drivelines/ (the same
// numbers) and the parts they are built from.
#pragma once

#include <string>

#include "gearrattle/driveline.h"

namespace gearrattle::core {

inline DrivelineBody Body(std::string name, double inertia, double drag = 0.0, double viscous = 0.0) {
  DrivelineBody b;
  b.name = std::move(name);
  b.inertia_kg_m2 = inertia;
  b.drag_torque_nm = drag;
  b.viscous_drag_nm_s = viscous;
  return b;
}

inline DrivelineMesh Mesh(std::string name, std::string driver, std::string driven, int driver_teeth,
                          int driven_teeth, double half_backlash_m) {
  DrivelineMesh m;
  m.name = std::move(name);
  m.driver = std::move(driver);
  m.driven = std::move(driven);
  m.driver_teeth = driver_teeth;
  m.driven_teeth = driven_teeth;
  m.module_mm = 2.5;
  m.half_backlash_m = half_backlash_m;
  m.mesh_stiffness_n_per_m = 2e8;
  m.damping_ratio = 0.05;
  return m;
}

inline DrivelineCoupling Shaft(std::string name, std::string input, std::string output, double k, double c) {
  DrivelineCoupling s;
  s.name = std::move(name);
  s.input = std::move(input);
  s.output = std::move(output);
  s.stiffness_nm_per_rad = k;
  s.damping_nm_s_per_rad = c;
  return s;
}

// Neutral rattle at idle (examples/drivelines/neutral_rattle.json): the flywheel's speed
// prescribed with two firing orders of a four-cylinder engine, a two-stage clutch damper
// (pre-damper of `predamper` N m/rad to +-knees, main stage beyond), the input shaft, the
// constant mesh to the countershaft, and three loose gears on the stationary main shaft
// driven by the countershaft's pinions.
inline DrivelineModel NeutralRattle(double rpm = 800.0, double predamper = 40.0) {
  DrivelineModel d;
  d.bodies = {Body("flywheel", 0.15), Body("input shaft", 3e-3),
              Body("countershaft", 2.5e-3, 0.15, 1e-4), Body("1st gear", 1.5e-3, 0.08, 2e-4),
              Body("2nd gear", 9e-4, 0.06, 2e-4), Body("3rd gear", 5e-4, 0.05, 2e-4)};
  DrivelineCoupling clutch;
  clutch.name = "clutch damper";
  clutch.input = "flywheel";
  clutch.output = "input shaft";
  clutch.drive_stages = {{0.0, predamper, 0.02}, {0.06, 800.0, 0.3}};
  clutch.coast_stages = {{0.0, predamper, 0.02}, {0.05, 600.0, 0.3}};
  d.couplings = {clutch};
  d.meshes = {Mesh("constant mesh", "input shaft", "countershaft", 20, 38, 40e-6),
              Mesh("1st", "countershaft", "1st gear", 13, 38, 60e-6),
              Mesh("2nd", "countershaft", "2nd gear", 19, 33, 55e-6),
              Mesh("3rd", "countershaft", "3rd gear", 26, 29, 50e-6)};
  d.excitation.body = "flywheel";
  d.excitation.speed_rpm = rpm;
  d.excitation.firing_order = 2.0;
  d.excitation.prescribed = true;
  d.excitation.acceleration_harmonics = {{1, 300.0, 0.0}, {2, 60.0, 0.7}};
  return d;
}

// An idler train (examples/drivelines/idler_train.json): the input's speed prescribed, an
// idler, the output with a load.
inline DrivelineModel IdlerTrainDriveline(double rpm = 1500.0, double load = 0.6) {
  DrivelineModel d;
  d.bodies = {Body("input", 2e-3), Body("idler", 4e-4, 0.05, 5e-5), Body("output", 1.2e-3, 0.0, 1e-4)};
  d.bodies[2].load_torque_nm = load;
  d.meshes = {Mesh("input-idler", "input", "idler", 24, 31, 50e-6),
              Mesh("idler-output", "idler", "output", 31, 40, 50e-6)};
  d.excitation.body = "input";
  d.excitation.speed_rpm = rpm;
  d.excitation.firing_order = 1.0;
  d.excitation.prescribed = true;
  d.excitation.acceleration_harmonics = {{1, 800.0, 0.0}, {2, 200.0, 0.0}};
  return d;
}

// A geared rotor (examples/drivelines/geared_rotor.json): a motor's speed prescribed, a
// shaft to the pinion, which runs on compliant bearings with a clearance, the gear with
// a load and a harmonic load torque of order 2.
inline DrivelineModel GearedRotor() {
  DrivelineModel d;
  d.bodies = {Body("motor", 0.02), Body("pinion", 5e-4), Body("gear", 4e-3, 0.0, 2e-3)};
  d.bodies[1].bearing = DrivelineBearing{2.0, 5e7, 300.0, 15e-6};
  d.bodies[2].load_torque_nm = 8.0;
  d.couplings = {Shaft("motor shaft", "motor", "pinion", 2e4, 1.0)};
  DrivelineMesh mesh = Mesh("mesh", "pinion", "gear", 23, 47, 60e-6);
  mesh.module_mm = 3.0;
  mesh.mesh_stiffness_n_per_m = 3e8;
  d.meshes = {mesh};
  d.excitation.body = "motor";
  d.excitation.speed_rpm = 1800.0;
  d.excitation.firing_order = 1.0;
  d.excitation.acceleration_harmonics = {{1, 400.0, 0.0}};
  d.excitation.torques = {{"gear", 2, 6.0, 0.4}};
  return d;
}

}  // namespace gearrattle::core
