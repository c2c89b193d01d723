// A driveline in physical terms (docs/drivelines.md): bodies with inertias and drags,
// torsional couplings (shafts, multi-stage clutch dampers), gear meshes with base radii
// and backlash, bearings with a clearance, and the excitation (one body's prescribed
// speed fluctuation, or harmonic torques), resolved into the coupled system of
// gearrattle/system.h and its results read back per mesh, clutch stage and body.
//
// The frame turns with the nominal speeds: body i turns at r_i W on average, W the
// excitation body's speed and r_i its ratio to it (shafts keep the ratio, a mesh scales
// it by R_driver / R_driven). Its coordinate is its angle theta_i beyond that rotation;
// with a prescribed body p, theta_i = r_i theta_p(t) + phi_i and the coordinates are the
// relative angles phi_i, in which p is a base excitation: -J_i r_i theta_p''(t) on every
// body (and the drags' share of theta_p'). Every gap (a shaft's wind-up, a mesh's
// R_a theta_a - R_b theta_b, a bearing's displacement) is the same in both frames.
// Angles in rad, torques in N m, mesh and bearing displacements in m. Violations name
// "driveline.<path>" ("driveline.meshes[1].half_backlash_m").
#pragma once

#include <array>
#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "gearrattle/gear_pair.h"
#include "gearrattle/system.h"
#include "gearrattle/system_steady_state.h"

namespace gearrattle::core {

// A body's translation on compliant bearings, along the line of action of its one mesh.
struct DrivelineBearing {
  double mass_kg = 0.0;             // > 0, the mass that moves on the bearing
  double stiffness_n_per_m = 0.0;   // > 0
  double damping_n_s_per_m = 0.0;   // >= 0 (while in contact, with a clearance)
  double clearance_m = 0.0;         // >= 0, half the play (0: no play, a linear support)
};

struct DrivelineBody {
  std::string name;
  double inertia_kg_m2 = 0.0;       // > 0 (the prescribed body's does not enter)
  double drag_torque_nm = 0.0;      // constant, against the rotation (churning, seals)
  double viscous_drag_nm_s = 0.0;   // >= 0, torque per rad/s of the body's speed
  // false: the viscous drag acts on the absolute speed r_i W + theta_i' (bearings to
  // ground: its mean share c r_i W is a drag torque); true: on theta_i' only (a loose
  // gear's film on a shaft turning at its mean speed).
  bool viscous_drag_to_mean_speed = false;
  double load_torque_nm = 0.0;      // constant, against the rotation: the power delivered
  double drive_torque_nm = 0.0;     // constant, with the rotation (a torque-driven line)
  std::optional<DrivelineBearing> bearing;
};

// One stage of a clutch damper's side: beyond `knee_rad` (of wind-up, from 0) the
// coupling's torsional stiffness and damping are these, up to the next knee.
struct ClutchStage {
  double knee_rad = 0.0;               // >= 0, increasing along the side
  double stiffness_nm_per_rad = 0.0;   // >= the previous stage's
  double damping_nm_s_per_rad = 0.0;   // >= the previous stage's
};

// A torsional coupling of two bodies, wind-up g = theta_input - theta_output: a shaft (linear
// stiffness and damping) or a clutch damper (stages per side: drive g > 0, coast g < 0;
// between the first knees of the two sides it is free, a free play).
struct DrivelineCoupling {
  std::string name, input, output;
  double stiffness_nm_per_rad = 0.0;
  double damping_nm_s_per_rad = 0.0;
  std::vector<ClutchStage> drive_stages, coast_stages;  // none: a shaft
  bool is_clutch() const { return !drive_stages.empty() || !coast_stages.empty(); }
};

// A mesh: power flows from driver to driven, g = R_driver theta_driver - R_driven
// theta_driven (plus the bearings' displacements along the line of action); the drive
// flank is in contact beyond +b, the coast flank below -b.
struct DrivelineMesh {
  std::string name, driver, driven;
  // Base radii, or teeth with the module and the pressure angle (R = m z cos(a) / 2).
  double driver_base_radius_m = 0.0, driven_base_radius_m = 0.0;
  int driver_teeth = 0, driven_teeth = 0;
  double module_mm = 0.0;
  double pressure_angle_deg = 20.0;
  double half_backlash_m = 50e-6;
  double mesh_stiffness_n_per_m = 1e8;
  // c_m = 2 zeta sqrt(k_m m_e), 1 / m_e = R_driver^2 / J_driver + R_driven^2 / J_driven
  // (a prescribed body's term is 0), unless the coefficient is given.
  double damping_ratio = 0.05;
  std::optional<double> damping_n_s_per_m;
  bool linear_damping = false;  // true: damping always (GSLD); false: in contact (GSND)
};

// A harmonic torque T sin(order w t + phi) on a body.
struct DrivelineTorque {
  std::string body;
  int order = 1;
  double amplitude_nm = 0.0;
  double phase_rad = 0.0;
};

// The excitation body turns at speed_rpm (every nominal speed follows from it); the
// forcing frequency is f = firing_order * rpm / 60, its harmonics engine orders. When
// `prescribed`, that body's motion is given: the nominal speed plus the angular
// acceleration sum_j A_j sin(j w t + phi_j).
struct DrivelineExcitation {
  std::string body;
  double speed_rpm = 0.0;
  double firing_order = 1.0;
  bool prescribed = true;
  std::vector<HarmonicSpec> acceleration_harmonics;  // rad/s^2, orders 1..8
  std::vector<DrivelineTorque> torques;              // orders 1..8
  double excitation_scale = 1.0;  // multiplies every harmonic (rattle maps)
};

struct DrivelineModel {
  std::vector<DrivelineBody> bodies;
  std::vector<DrivelineCoupling> couplings;
  std::vector<DrivelineMesh> meshes;
  DrivelineExcitation excitation;
};

// The forcing's and the spectrum's highest order: the orbit's Fourier coefficients, from
// which the physical powers are computed, run to 8 (CoordinateMetrics).
inline constexpr int kMaxDrivelineOrder = 8;

// What each element of the resolved system stands for.
struct DrivelineElement {
  enum class Kind { kMesh, kClutchStage, kBearing };
  Kind kind = Kind::kMesh;
  int owner = 0;           // index of the mesh, coupling or body
  bool drive_side = true;  // a clutch stage: on the drive side (its stop the upper)
  int stage = 0;           // a clutch stage's index on its side
  double effective_mass = 0.0;  // 1 / (w^T M^-1 w): kg (meshes, bearings), kg m^2 (stages)
};

struct ResolvedDriveline {
  SystemModel system;
  int prescribed = -1;                     // body index, -1 without one
  std::vector<double> ratio;               // per body: r_i
  std::vector<double> nominal_speed_rad_s; // per body: r_i W
  std::vector<int> rotation_coordinate;    // per body, -1 for the prescribed body
  std::vector<int> bearing_coordinate;     // per body, -1 without a bearing
  std::vector<DrivelineElement> elements;  // per system element
  // theta_p(t)'s Fourier coefficients (Q_k, k = 0..8, convention of CoordinateMetrics):
  // zero without a prescribed body.
  std::array<std::complex<double>, 9> prescribed_angle{};
  double omega_rad_s = 0.0;                // w
  // The coordinates' scale: over the elements, the largest stop distance over its
  // direction's largest entry on a rotation (how far an angle moves to reach a stop: b / R
  // for a mesh, in rad; a bearing's play only when no element turns a body). The system's own length scale is the stops' (a mesh's b, in m), too
  // small a tolerance for angles of a few mrad.
  double coordinate_scale = 1.0;
};

// The strobe tolerance of a driveline's steady state: its coordinate scale times 1e-11
// (exact) or the system engine's 1e-9 (CVODE). Not the engine's exact 1e-13: orbits of a
// few dozen impacts per period through two meshes repeat to 1e-12 to 1e-11 of the scale
// and no closer (the idler train at 500 rpm converges in 33 periods at 1e-11, not in
// 3,000 at 1e-13), and 1e-11 of a few mrad is still 1e-14 rad.
double DrivelineStrobeTolerance(const ResolvedDriveline& resolved, const SolverOptions& solver);

// Throws InvalidInputError naming every bad field: unknown or repeated names, a coupling
// or mesh of a body with itself, a body in no coupling or mesh, gear ratios that
// disagree around a loop, non-positive inertias or radii, knees not increasing, a stage
// softer than the one before it, an excitation body not in the driveline, a torque on
// the prescribed body, orders outside 1..8, and a driveline that turns freely (no
// prescribed body): with unbalanced mean torques its speed drifts; balanced, its neutral
// angle has no steady state (not supported yet). A driveline larger than `limits` allow
// (its coordinates, its elements) is refused before anything is built.
ResolvedDriveline ResolveDriveline(const DrivelineModel& driveline,
                                   const SystemLimits& limits = SystemLimits{});

// The metrics of one contact (a mesh, a clutch stage, a bearing's play), as the gear
// pair's rattle metrics (docs/rattle.md): entries per second on each side, |g'| at entry,
// the kinetic energy brought into the contacts per second (sum 1/2 m_eff g'^2 / D), its
// rattle index and the damping's power in contact.
struct DrivelineContactResult {
  std::string name;
  std::string kind;   // "mesh", "clutch stage", "bearing"
  std::string owner;  // the mesh, coupling or body
  double knee_rad = 0.0;  // a clutch stage's
  int entries_drive = 0, entries_coast = 0;
  double impact_rate_drive_hz = 0.0, impact_rate_coast_hz = 0.0;
  double contact_fraction_drive = 0.0, contact_fraction_coast = 0.0;
  double impact_velocity_rms = 0.0, impact_velocity_max = 0.0;  // m/s, or rad/s (stages)
  double impact_energy_rate_w = 0.0;
  double rattle_index = 0.0;
  double dissipated_power_w = 0.0;
};

struct DrivelineOrderLine {
  double engine_order = 0.0;  // k * firing_order
  double angle_rad = 0.0;     // |Theta_k| of the body's absolute angle beyond its rotation
  double speed_rad_s = 0.0;   // k w |Theta_k|
};

struct DrivelineBodyResult {
  std::string name;
  double nominal_speed_rpm = 0.0;
  bool prescribed = false;
  // phi_i = theta_i - r_i theta_p: the motion relative to the prescribed body carried
  // through the ratios (theta_i itself without a prescribed body).
  double relative_max_rad = 0.0, relative_min_rad = 0.0, relative_rms_rad = 0.0;
  double relative_speed_rms_rad_s = 0.0;
  double relative_speed_max_rad_s = 0.0, relative_speed_min_rad_s = 0.0;  // of phi_i'
  std::vector<DrivelineOrderLine> orders;  // of theta_i, orders 1..8 of the forcing
  bool has_bearing = false;
  double bearing_max_m = 0.0, bearing_min_m = 0.0, bearing_rms_m = 0.0;
};

struct DrivelineResult {
  std::vector<DrivelineContactResult> contacts;  // meshes, then clutch stages, then bearings
  std::vector<DrivelineBodyResult> bodies;
  // Mean powers over the orbit in the fixed frame: what the prescribed body and the
  // applied torques put in, what the damping and the drags take out, what the loads take.
  // On a periodic orbit input = dissipated + load.
  double input_power_w = 0.0;
  double dissipated_power_w = 0.0;
  double load_power_w = 0.0;
  double prescribed_mean_torque_nm = 0.0;  // the prescribed body's drive torque, mean
  double impact_energy_rate_w = 0.0;       // over every contact
  double rattle_index = 0.0;               // RattleIndex of the sum
};

// The physical metrics of a converged steady result of the resolved system.
DrivelineResult DescribeDriveline(const DrivelineModel& driveline,
                                  const ResolvedDriveline& resolved,
                                  const SystemSteadyResult& result);

}  // namespace gearrattle::core
