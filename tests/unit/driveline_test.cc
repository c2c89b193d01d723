// Drivelines in physical terms (gearrattle/driveline.h): the resolution into a system
// against the loose-gear model it generalizes, statics of gear ratios, shafts and clutch
// stages, the knees as switches, the power balance in the fixed frame, the coupled
// countershaft's limit of independent loose gears, and bad drivelines naming the field.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "driveline_test_models.h"
#include "gearrattle/driveline.h"
#include "gearrattle/driveline_parameter.h"
#include "gearrattle/model.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/system_simulate.h"
#include "gearrattle/system_steady_state.h"
#include "system_test_models.h"

namespace gearrattle::core {
namespace {

constexpr double kPi = std::numbers::pi;

// The loose gear of the gearbox example's 2nd gear, as today's loose-gear input.
LooseGearSpec Loose() {
  LooseGearSpec loose;
  loose.shaft_speed_rpm = 800.0;
  loose.firing_order = 2.0;
  loose.acceleration_harmonics = {{1, 500.0, 0.0}, {2, 120.0, 0.6}, {3, 40.0, 1.2}};
  loose.drag_torque_nm = 0.08;
  loose.viscous_drag_nm_s = 2e-4;
  return loose;
}

GearPairSpec LoosePair() {
  GearPairSpec g;
  g.pinion_teeth = 20;
  g.gear_teeth = 36;
  g.module_mm = 2.5;
  g.gear_inertia_kg_m2 = 8e-4;
  g.half_backlash_m = 55e-6;
  g.mesh_stiffness_n_per_m = 2e8;
  g.damping_ratio = 0.1;
  return g;
}

// The same loose gear as a driveline: the pinion prescribed, the gear on the mesh.
DrivelineModel LooseGearDriveline(const GearPairSpec& g, const LooseGearSpec& loose, bool linear) {
  DrivelineModel d;
  d.bodies = {Body("pinion", g.pinion_inertia_kg_m2),
              Body("gear", g.gear_inertia_kg_m2, loose.drag_torque_nm, loose.viscous_drag_nm_s)};
  DrivelineMesh m = Mesh("mesh", "pinion", "gear", g.pinion_teeth, g.gear_teeth, g.half_backlash_m);
  m.module_mm = g.module_mm;
  m.mesh_stiffness_n_per_m = g.mesh_stiffness_n_per_m;
  m.damping_ratio = g.damping_ratio;
  m.linear_damping = linear;
  d.meshes = {m};
  d.excitation.body = "pinion";
  d.excitation.speed_rpm = loose.shaft_speed_rpm;
  d.excitation.firing_order = loose.firing_order;
  d.excitation.acceleration_harmonics = loose.acceleration_harmonics;
  return d;
}

std::complex<double> Phasor(const SystemHarmonic& h, int i) {
  return std::polar(h.amplitude[i], h.phase_rad.empty() ? 0.0 : h.phase_rad[i]);
}

// The resolution in the rotating frame is the loose gear's model written in the gear's
// angle: x = -R_g phi. Entry by entry, to 1e-14 of each (a few roundings apart: the
// loose gear scales R_p A by m, the driveline J r A, and J r = m R_g R_p).
TEST(Driveline, OneLooseGearWithItsPinionPrescribedResolvesToTheLooseGearModel) {
  for (const DampingLaw law : {DampingLaw::kNonlinear, DampingLaw::kLinear}) {
    SCOPED_TRACE(std::string(ToString(law)));
    LoadingSpec loading;
    loading.loose_gear = Loose();
    const ResolvedModel resolved = ResolveModel(LoosePair(), loading, law);
    const Model& model = resolved.model;
    const SystemModel pair = GearPairAsSystem(model);
    const ResolvedDriveline r = ResolveDriveline(LooseGearDriveline(LoosePair(), Loose(), law == DampingLaw::kLinear));
    const SystemModel& s = r.system;
    ASSERT_EQ(s.size(), 1);
    ASSERT_EQ(s.clearances.size(), 1u);
    const double rg = resolved.gear_base_radius_m;
    auto near = [](double a, double b) { EXPECT_NEAR(a, b, 1e-14 * std::abs(b)) << a << " vs " << b; };
    near(s.mass[0][0], pair.mass[0][0] * rg * rg);
    near(s.damping[0][0], pair.damping[0][0] * rg * rg);
    near(s.clearances[0].direction[0], -rg * pair.clearances[0].direction[0]);
    EXPECT_EQ(*s.clearances[0].upper, *pair.clearances[0].upper);
    EXPECT_EQ(*s.clearances[0].lower, *pair.clearances[0].lower);
    EXPECT_EQ(s.clearances[0].stiffness, pair.clearances[0].stiffness);
    near(s.clearances[0].damping, pair.clearances[0].damping);
    near(s.forcing.frequency_hz, pair.forcing.frequency_hz);
    near(s.forcing.mean[0], -rg * pair.forcing.mean[0]);
    ASSERT_EQ(s.forcing.harmonics.size(), pair.forcing.harmonics.size());
    for (std::size_t j = 0; j < pair.forcing.harmonics.size(); ++j) {
      EXPECT_EQ(s.forcing.harmonics[j].order, pair.forcing.harmonics[j].order);
      const std::complex<double> want = -rg * Phasor(pair.forcing.harmonics[j], 0);
      EXPECT_LT(std::abs(Phasor(s.forcing.harmonics[j], 0) - want), 1e-14 * std::abs(want));
    }

    // And the same orbit: both are solved by the exact engines (1e-12 b on the strobe
    // state, as SystemEngine.AGearPairAsASystemGivesTheGearPairEnginesResults).
    SteadyStateOptions options;
    options.keep_orbit_samples = false;
    const SteadyStateResult gear_pair = SolveSteadyState(model, options);
    const SystemSteadyResult system = SolveSystemSteadyState(s, SystemSteadyOptions{});
    ASSERT_TRUE(gear_pair.converged());
    ASSERT_TRUE(system.converged()) << system.message;
    ASSERT_EQ(system.multiplicity, gear_pair.multiplicity);
    const double b = model.half_backlash_m;
    EXPECT_NEAR(-rg * system.strobe_states.back()[0], gear_pair.poincare_points.back().x_m, 1e-12 * b);
    const DrivelineResult d = DescribeDriveline(LooseGearDriveline(LoosePair(), Loose(), false), r, system);
    ASSERT_EQ(d.contacts.size(), 1u);
    EXPECT_EQ(d.contacts[0].entries_drive, gear_pair.metrics.entries_driving);
    EXPECT_EQ(d.contacts[0].entries_coast, gear_pair.metrics.entries_driven);
    // The impact energy: 1/2 m_e v^2 per entry with the same m_e; the velocities agree to
    // the strobe's 1e-12 b times the rates, so 1e-9 relative.
    EXPECT_NEAR(d.contacts[0].impact_energy_rate_w, gear_pair.metrics.impact_energy_rate_w,
                1e-9 * gear_pair.metrics.impact_energy_rate_w);
    EXPECT_NEAR(d.contacts[0].rattle_index, gear_pair.metrics.rattle_index, 1e-9);
    EXPECT_GT(gear_pair.metrics.impact_energy_rate_w, 0.0);  // it rattles: the test compares impacts
    std::printf("[ measured ] %s: energy rate %.6e W against %.6e W\n", std::string(ToString(law)).c_str(),
                d.contacts[0].impact_energy_rate_w, gear_pair.metrics.impact_energy_rate_w);
  }
}

// Statics through two meshes and a shaft: the load torque on the wheel reaches the output
// through the shaft (wind-up T / k), the idler-output mesh carries T / R_out, the idler's
// drag adds to what the first mesh carries. Every mesh on its drive flank at b + F / k.
// To 1e-9 of the deflections: the strobe converges to 1e-13 of the length scale, and
// the static state is reached through the iteration's contraction only.
TEST(Driveline, WithNoExcitationEveryMeshSitsOnItsDriveFlankAtTheStaticDeflection) {
  DrivelineModel d = IdlerTrainDriveline(1500.0, 0.0);
  d.excitation.acceleration_harmonics.clear();
  d.bodies.push_back(Body("wheel", 5e-3, 0.0, 0.0));
  d.bodies[3].load_torque_nm = 12.0;
  d.couplings = {Shaft("output shaft", "output", "wheel", 3000.0, 0.5)};
  const ResolvedDriveline r = ResolveDriveline(d);
  const SystemSteadyResult s = SolveSystemSteadyState(r.system, SystemSteadyOptions{});
  ASSERT_TRUE(s.converged()) << s.message;
  const std::vector<double>& state = s.strobe_states.back();
  auto gap = [&](const std::vector<double>& w) {
    double g = 0.0;
    for (std::size_t i = 0; i < w.size(); ++i) g += w[i] * state[i];
    return g;
  };
  const double r_in = d.meshes[0].module_mm * 1e-3 * 24 * std::cos(20 * kPi / 180) / 2;
  const double r_idler = d.meshes[0].module_mm * 1e-3 * 31 * std::cos(20 * kPi / 180) / 2;
  const double r_out = d.meshes[0].module_mm * 1e-3 * 40 * std::cos(20 * kPi / 180) / 2;
  const double k = d.meshes[0].mesh_stiffness_n_per_m, b = d.meshes[0].half_backlash_m;
  // The viscous drags (to ground) take c W at the nominal speeds W as well.
  const double w_in = 2 * kPi * d.excitation.speed_rpm / 60;
  const double w_idler = w_in * r_in / r_idler, w_out = w_in * r_in / r_out;
  const double f2 = (12.0 + d.bodies[2].viscous_drag_nm_s * w_out) / r_out;
  const double f1 = (d.bodies[1].drag_torque_nm + d.bodies[1].viscous_drag_nm_s * w_idler + f2 * r_idler) / r_idler;
  const double wind_up = 12.0 / 3000.0;
  ASSERT_EQ(r.system.clearances.size(), 2u);
  EXPECT_NEAR(gap(r.system.clearances[0].direction), b + f1 / k, 1e-9 * f1 / k);
  EXPECT_NEAR(gap(r.system.clearances[1].direction), b + f2 / k, 1e-9 * f2 / k);
  const int output = r.rotation_coordinate[2], wheel = r.rotation_coordinate[3];
  EXPECT_NEAR(state[output] - state[wheel], wind_up, 1e-9 * wind_up);
  const DrivelineResult result = DescribeDriveline(d, r, s);
  EXPECT_EQ(result.contacts[0].contact_fraction_drive, 1.0);
  EXPECT_EQ(result.contacts[1].contact_fraction_drive, 1.0);
  // The prescribed input delivers F1 R_in; its power is the load's and the idler's drag.
  EXPECT_NEAR(result.prescribed_mean_torque_nm, f1 * r_in, 1e-12 * f1 * r_in);
  EXPECT_NEAR(result.load_power_w, 12.0 * w_in * r_in / r_out, 1e-12 * result.load_power_w);
  EXPECT_NEAR(result.input_power_w, result.load_power_w + result.dissipated_power_w, 1e-12 * result.input_power_w);
  EXPECT_NEAR(result.bodies[3].nominal_speed_rpm, d.excitation.speed_rpm * r_in / r_out, 1e-12 * 1000);
}

// A clutch damper of a free play and two stages on the drive side, one on the coast side.
DrivelineModel ClutchOnly(double load) {
  DrivelineModel d;
  d.bodies = {Body("flywheel", 0.1), Body("input shaft", 4e-3, 0.0, 0.0)};
  d.bodies[1].load_torque_nm = load;
  DrivelineCoupling clutch;
  clutch.name = "clutch";
  clutch.input = "flywheel";
  clutch.output = "input shaft";
  clutch.drive_stages = {{0.0, 0.0, 0.0}, {0.02, 50.0, 0.1}, {0.08, 400.0, 0.5}};
  clutch.coast_stages = {{0.01, 30.0, 0.05}};
  d.couplings = {clutch};
  d.excitation.body = "flywheel";
  d.excitation.speed_rpm = 800.0;
  d.excitation.firing_order = 2.0;
  return d;
}

TEST(Driveline, AClutchStageOfZeroStiffnessIsAFreePlayAndTheKneesAreTheElementsStops) {
  const ResolvedDriveline r = ResolveDriveline(ClutchOnly(0.0));
  EXPECT_EQ(r.system.stiffness[0][0], 0.0);  // between -0.01 and 0.02 nothing acts
  EXPECT_EQ(r.system.damping[0][0], 0.0);
  ASSERT_EQ(r.system.clearances.size(), 3u);
  const ClearanceSpec& second = r.system.clearances[0];
  const ClearanceSpec& third = r.system.clearances[1];
  const ClearanceSpec& coast = r.system.clearances[2];
  EXPECT_EQ(*second.upper, 0.02);
  EXPECT_EQ(second.stiffness, 50.0);
  EXPECT_EQ(*third.upper, 0.08);
  EXPECT_EQ(third.stiffness, 350.0);  // what the stage adds to the one before it
  EXPECT_EQ(third.damping, 0.4);
  EXPECT_EQ(*coast.lower, -0.01);
  // g = theta_flywheel - theta_input = -phi_input.
  EXPECT_EQ(second.direction[0], -1.0);
}

// Statics of the stages: a load of 0.5 N m winds the damper into its second stage
// (0.02 + 0.5 / 50 = 0.03 rad); 10 N m into its third, where 50 (g - 0.02) +
// 350 (g - 0.08) = 10 gives g = 0.0975 rad exactly. 1e-9 relative, as the statics above.
TEST(Driveline, AClutchDampersStaticWindUpFollowsItsStages) {
  for (const auto& [load, wind_up] : {std::pair{0.5, 0.03}, std::pair{10.0, 0.0975}}) {
    const ResolvedDriveline r = ResolveDriveline(ClutchOnly(load));
    const SystemSteadyResult s = SolveSystemSteadyState(r.system, SystemSteadyOptions{});
    ASSERT_TRUE(s.converged()) << s.message;
    EXPECT_NEAR(-s.strobe_states.back()[0], wind_up, 1e-9 * wind_up);
  }
}

class EventSink final : public SystemTrajectorySink {
 public:
  void OnSamples(const SystemSampleBlock& block) override {
    t.insert(t.end(), block.t_s.begin(), block.t_s.end());
    q.insert(q.end(), block.q.begin(), block.q.end());
  }
  void OnClearanceEvent(const ClearanceEvent& event) override { events.push_back(event); }
  std::vector<double> t, q;
  std::vector<ClearanceEvent> events;
};

// Released from 0.15 rad of wind-up, the input shaft swings back through the stages:
// every switch of an element happens where the wind-up is that stage's knee (sampled at
// the switch times: to 1e-12 rad, the engine locates a switch to round-off).
TEST(Driveline, AClutchDampersKneesAreElementSwitchesAtTheStatedAngles) {
  const DrivelineModel d = ClutchOnly(0.0);
  const ResolvedDriveline r = ResolveDriveline(d);
  SystemSimulationOptions options;
  options.initial_q = {-0.15};
  options.t_end_s = 0.5;
  EventSink first;
  SimulateSystem(r.system, options, &first);
  ASSERT_GE(first.events.size(), 6u);
  for (const ClearanceEvent& e : first.events) options.sample_times_s.push_back(e.t_s);
  EventSink sampled;
  SimulateSystem(r.system, options, &sampled);
  ASSERT_EQ(sampled.t.size(), first.events.size());
  const double knees[] = {0.02, 0.08, -0.01};
  int coast = 0;
  for (std::size_t i = 0; i < first.events.size(); ++i) {
    const double wind_up = -sampled.q[i];
    EXPECT_NEAR(wind_up, knees[first.events[i].clearance], 1e-12) << "event " << i;
    coast += first.events[i].clearance == 2;
  }
  EXPECT_GT(coast, 0);  // the swing reaches the coast side too
}

// A driveline's powers in the fixed frame: the prescribed body's mean power (from the
// orbit's Fourier coefficients and the bodies' equations) against the damping's and the
// drags' (from the system's dissipation integral). On a periodic orbit they balance.
// Both come from the arcs' Gauss rules, which hold an integral to ~1e-9 of itself here
// (the system's own balance in the turning frame is off by 3e-10 to 8e-10 W), and the
// prescribed power is a sum of terms up to ~100 times the vibration's share of it (the
// base excitation's work on each body, which cancels between contact and free flight):
// measured, the balance is within 7e-7 of the vibration's dissipation and 1.3e-9 of the
// input. So: 1e-5 of the vibration's dissipation (a missing or wrong term of the formula
// would be of its order) and 1e-8 of the input. The orbit's own mismatch (it repeats to
// the strobe tolerance) moves the fixed frame's kinetic energy by sum J_i W_i dv_i, which
// one more walk of the orbit put at 3e-11 of the input or less when measured: not the limit.
TEST(Driveline, ThePrescribedBodysMeanPowerIsTheDissipatedPowerOnPeriodicOrbits) {
  for (const auto& [name, model] : {std::pair{"idler train rattling, 500 rpm", IdlerTrainDriveline(500.0, 0.3)},
                                    std::pair{"idler train rattling, 1500 rpm", IdlerTrainDriveline(1500.0, 0.6)},
                                    std::pair{"neutral rattle, soft pre-damper", NeutralRattle(800.0, 10.0)},
                                    std::pair{"geared rotor", GearedRotor()}}) {
    SCOPED_TRACE(name);
    const ResolvedDriveline r = ResolveDriveline(model);
    SystemSteadyOptions options;
    options.tolerance = DrivelineStrobeTolerance(r, options.solver);
    const SystemSteadyResult s = SolveSystemSteadyState(r.system, options);
    ASSERT_TRUE(s.converged()) << s.message;
    const DrivelineResult d = DescribeDriveline(model, r, s);
    int entries = 0;
    for (const DrivelineContactResult& c : d.contacts) entries += c.entries_drive + c.entries_coast;
    const double vibration = s.dissipated_power_w;
    ASSERT_GT(vibration, 0.0);
    const double balance = d.input_power_w - d.dissipated_power_w - d.load_power_w;
    EXPECT_NEAR(balance, 0.0, 1e-5 * vibration);
    EXPECT_NEAR(balance, 0.0, 1e-8 * d.input_power_w);
    std::printf("[ measured ] %s: period %d, %d entries, input %.9e W, load %.9e W, vibration %.3e W, "
                "balance %.1e of the vibration, %.1e of the input\n",
                name, s.multiplicity, entries, d.input_power_w, d.load_power_w, vibration,
                balance / vibration, balance / d.input_power_w);
  }
}

// Loose gears on a countershaft tied to the prescribed input by a shaft: as the
// countershaft's inertia grows against the loose gears' (their reaction moves it less)
// and its shaft stiffens with it (its resonance moves away from the forcing), each loose
// gear tends to the independent loose gear whose pinion turns with the input.
TEST(Driveline, CoupledLooseGearsTendToTheIndependentOnesAsTheCountershaftStiffens) {
  const LooseGearSpec loose = Loose();
  const GearPairSpec pair = LoosePair();
  LoadingSpec loading;
  loading.loose_gear = loose;
  SteadyStateOptions options;
  options.keep_orbit_samples = false;
  const SteadyStateResult independent = SolveSteadyState(ResolveModel(pair, loading, DampingLaw::kNonlinear).model, options);
  ASSERT_TRUE(independent.converged());
  const double want = independent.metrics.impact_energy_rate_w;
  ASSERT_GT(want, 0.0);
  double previous = 1.0;
  for (const double scale : {1e1, 1e2, 1e3, 1e4}) {
    DrivelineModel d = LooseGearDriveline(pair, loose, false);
    d.bodies[0].name = "countershaft";
    d.bodies[0].inertia_kg_m2 = scale * pair.gear_inertia_kg_m2;
    d.meshes[0].driver = "countershaft";
    d.bodies.insert(d.bodies.begin(), Body("input", 0.1));
    d.excitation.body = "input";
    const double w = 2 * kPi * loose.shaft_speed_rpm / 60 * loose.firing_order;
    // Its resonance sqrt(k / J) at sqrt(scale) * 30 times the forcing frequency, damped
    // at 5 % (undamped, the impacts would ring it for ever).
    const double j = d.bodies[1].inertia_kg_m2;
    const double k = scale * 900.0 * w * w * j;
    d.couplings = {Shaft("countershaft", "input", "countershaft", k, 2 * 0.05 * std::sqrt(k * j))};
    const ResolvedDriveline r = ResolveDriveline(d);
    const SystemSteadyResult s = SolveSystemSteadyState(r.system, SystemSteadyOptions{});
    ASSERT_TRUE(s.converged()) << s.message;
    const double got = DescribeDriveline(d, r, s).contacts[0].impact_energy_rate_w;
    const double error = std::abs(got / want - 1.0);
    std::printf("[ measured ] countershaft %.0e x the gear's inertia: impact energy rate %.6e W, "
                "independent %.6e W, relative difference %.2e\n", scale, got, want, error);
    EXPECT_LT(error, 0.5 * previous);  // it converges
    previous = error;
  }
  // At 10^4 times the gear's inertia the inverse-inertia trend (3.0e-2 at 10) puts it
  // near 3e-5 (measured 3.7e-5).
  EXPECT_LT(previous, 1e-4);
}

std::vector<std::string> Fields(const DrivelineModel& d) {
  try {
    ResolveDriveline(d);
  } catch (const InvalidInputError& e) {
    std::vector<std::string> out;
    for (const FieldViolation& v : e.violations()) out.push_back(v.field);
    return out;
  }
  return {};
}

bool Names(const DrivelineModel& d, const std::string& field) {
  const std::vector<std::string> fields = Fields(d);
  for (const std::string& f : fields) {
    if (f == field) return true;
  }
  ADD_FAILURE() << "no violation of " << field << " (" << fields.size() << " others)";
  return false;
}

TEST(Driveline, BadDrivelinesNameTheField) {
  DrivelineModel d = NeutralRattle();
  EXPECT_TRUE(Fields(d).empty());

  d = NeutralRattle();
  d.meshes[1].driven = "countershaft";
  EXPECT_TRUE(Names(d, "driveline.meshes[1].driven"));  // a mesh of a body with itself

  d = NeutralRattle();
  d.bodies.push_back(Body("spare", 1e-3));
  EXPECT_TRUE(Names(d, "driveline.bodies[6].name"));  // in no coupling

  d = NeutralRattle();
  d.couplings[0].drive_stages[1].knee_rad = 0.0;
  EXPECT_TRUE(Names(d, "driveline.couplings[0].drive_stages[1].knee_rad"));  // knees not increasing

  d = NeutralRattle();
  d.couplings[0].drive_stages[1].stiffness_nm_per_rad = 10.0;
  EXPECT_TRUE(Names(d, "driveline.couplings[0].drive_stages[1].stiffness_nm_per_rad"));  // softer

  d = NeutralRattle();
  d.bodies[3].inertia_kg_m2 = -1e-3;
  EXPECT_TRUE(Names(d, "driveline.bodies[3].inertia_kg_m2"));

  d = NeutralRattle();
  d.excitation.body = "crankshaft";
  EXPECT_TRUE(Names(d, "driveline.excitation.body"));  // not in the driveline

  d = NeutralRattle();
  d.meshes[0].driver = "engine";
  EXPECT_TRUE(Names(d, "driveline.meshes[0].driver"));

  d = NeutralRattle();
  d.excitation.acceleration_harmonics.push_back({9, 10.0, 0.0});
  EXPECT_TRUE(Names(d, "driveline.excitation.acceleration_harmonics[2].order"));

  d = NeutralRattle();
  d.excitation.torques.push_back({"flywheel", 1, 5.0, 0.0});
  EXPECT_TRUE(Names(d, "driveline.excitation.torques[0].body"));  // the prescribed body

  d = NeutralRattle();
  d.meshes[2].driver_teeth = 0;
  EXPECT_TRUE(Names(d, "driveline.meshes[2].driver_base_radius_m"));

  d = NeutralRattle();
  d.meshes[2].name = "1st";
  EXPECT_TRUE(Names(d, "driveline.meshes[2].name"));  // two meshes of one name

  d = NeutralRattle();
  d.bodies[5].name = "clutch damper drive stage 2";  // a body is no contact...
  d.meshes[3].name = "clutch damper drive stage 2";  // ...but a mesh of a stage's name is
  d.meshes[3].driven = "clutch damper drive stage 2";
  EXPECT_TRUE(Names(d, "driveline.meshes"));

  d = NeutralRattle();
  for (int i = 0; i < 40; ++i) d.bodies.push_back(Body("spare " + std::to_string(i), 1e-3));
  EXPECT_TRUE(Names(d, "driveline.bodies"));  // more coordinates than a system may hold

  // A loop whose ratios disagree: a second mesh from the input shaft to the 3rd gear.
  d = NeutralRattle();
  // The walk from the flywheel reaches the 3rd gear through the new mesh first; the 3rd
  // gear's own mesh closes the loop and is named.
  d.meshes.push_back(Mesh("loop", "input shaft", "3rd gear", 20, 21, 50e-6));
  EXPECT_TRUE(Names(d, "driveline.meshes[3]"));
  EXPECT_EQ(Fields(d).size(), 1u);  // once, not from both of its ends
}

// Without a prescribed body the driveline turns freely: refused with the reason, one
// for mean torques that do not balance at the nominal speeds, another for a balanced one
// (its neutral angle has no steady state to find).
std::string Requirement(const DrivelineModel& d) {
  try {
    ResolveDriveline(d);
  } catch (const InvalidInputError& e) {
    EXPECT_EQ(e.violations().size(), 1u);
    EXPECT_EQ(e.violations()[0].field, "driveline.excitation.prescribed");
    return e.violations()[0].requirement;
  }
  ADD_FAILURE() << "accepted";
  return "";
}

TEST(Driveline, AFreelyTurningDrivelineIsRefusedWithTheReason) {
  DrivelineModel d = IdlerTrainDriveline(1500.0, 2.0);
  d.excitation.prescribed = false;
  d.excitation.acceleration_harmonics.clear();
  d.excitation.torques = {{"input", 1, 3.0, 0.0}};
  d.bodies[0].drive_torque_nm = 1.0;  // against the output's load of 2 N m at a slower speed
  EXPECT_NE(Requirement(d).find("must balance"), std::string::npos);

  // Balanced: the drive torque meets the idler's drag, the output's load and the viscous
  // drags at their speeds, each times its ratio (read off the prescribed resolution).
  DrivelineModel probe = d;
  probe.bodies[0].drive_torque_nm = 0.0;
  probe.excitation.prescribed = true;
  probe.excitation.torques.clear();
  const ResolvedDriveline r0 = ResolveDriveline(probe);
  double resisting = 0.0;
  for (std::size_t i = 1; i < d.bodies.size(); ++i) {
    resisting -= r0.ratio[i] * r0.system.forcing.mean[r0.rotation_coordinate[i]];
  }
  d.bodies[0].drive_torque_nm = resisting;
  EXPECT_NE(Requirement(d).find("neutral angle"), std::string::npos);
}

// A sweep's path: by index or name, to its canonical form, setting only its number; a path
// that is not a number of this driveline is refused naming the field.
TEST(DrivelineParameter, ParsesPathsAndSetsOnlyTheirNumber) {
  const DrivelineModel d = NeutralRattle();
  const DrivelineParameter stage =
      DrivelineParameter::Parse("couplings[clutch damper].drive_stages[1].stiffness_nm_per_rad", d, "inner");
  EXPECT_EQ(stage.path(), "couplings[0].drive_stages[1].stiffness_nm_per_rad");
  const DrivelineModel stiffer = stage.At(d, 900.0);
  EXPECT_EQ(stiffer.couplings[0].drive_stages[1].stiffness_nm_per_rad, 900.0);
  EXPECT_EQ(stiffer.couplings[0].coast_stages[1].stiffness_nm_per_rad, 600.0);  // untouched
  EXPECT_EQ(DrivelineParameter::Parse("excitation.speed_rpm", d, "inner").At(d, 950.0).excitation.speed_rpm, 950.0);
  EXPECT_EQ(DrivelineParameter::Parse("bodies[3].drag_torque_nm", d, "inner").At(d, 0.2).bodies[3].drag_torque_nm, 0.2);
  EXPECT_EQ(DrivelineParameter::Parse("meshes[2nd].half_backlash_m", d, "inner").path(), "meshes[2].half_backlash_m");

  DrivelineModel given = d;
  given.meshes[0].damping_n_s_per_m = 500.0;
  for (const auto& [path, model] : {std::pair{"bodies[99999999999999999999].drag_torque_nm", d},
                                    std::pair{"bodies[6].drag_torque_nm", d},
                                    std::pair{"bodies[flywheel].mass", d},
                                    std::pair{"couplings[0].drive_stages[2].knee_rad", d},
                                    std::pair{"meshes[0].damping_ratio", given},
                                    std::pair{"frequency_hz", d}}) {
    try {
      DrivelineParameter::Parse(path, model, "inner.system_parameter");
      ADD_FAILURE() << path << " accepted";
    } catch (const InvalidInputError& e) {
      EXPECT_EQ(e.violations().at(0).field, "inner.system_parameter") << path;
    }
  }
}

}  // namespace
}  // namespace gearrattle::core
