// Every class of bad input is rejected at the entry point with the field named.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "gearrattle/input_error.h"
#include "gearrattle/simulate.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/sweep.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Runs `action`, expects InvalidInputError, and returns its violations.
std::vector<FieldViolation> Violations(const std::function<void()>& action) {
  try {
    action();
  } catch (const InvalidInputError& error) {
    return error.violations();
  }
  ADD_FAILURE() << "no InvalidInputError thrown";
  return {};
}

bool Names(const std::vector<FieldViolation>& violations, const std::string& field) {
  for (const auto& v : violations) {
    if (v.field == field) return true;
  }
  return false;
}

struct GearCase {
  std::string field;
  std::function<void(GearPairSpec*)> spoil;
};

class GearPairRejection : public ::testing::TestWithParam<GearCase> {};

TEST_P(GearPairRejection, NamesTheFieldValueAndRange) {
  GearPairSpec gear;
  GetParam().spoil(&gear);
  const auto violations = Violations([&] { ResolveModel(gear, LoadingSpec{}, DampingLaw::kNonlinear); });
  ASSERT_TRUE(Names(violations, GetParam().field)) << GetParam().field;
  for (const auto& v : violations) {
    EXPECT_FALSE(v.value.empty());
    EXPECT_FALSE(v.requirement.empty());
  }
}

INSTANTIATE_TEST_SUITE_P(
    EveryField, GearPairRejection,
    ::testing::Values(
        GearCase{"model.gear_pair.pinion_teeth", [](GearPairSpec* g) { g->pinion_teeth = 0; }},
        GearCase{"model.gear_pair.gear_teeth", [](GearPairSpec* g) { g->gear_teeth = -3; }},
        GearCase{"model.gear_pair.module_mm", [](GearPairSpec* g) { g->module_mm = kNaN; }},
        GearCase{"model.gear_pair.module_mm", [](GearPairSpec* g) { g->module_mm = -2.0; }},
        GearCase{"model.gear_pair.pressure_angle_deg", [](GearPairSpec* g) { g->pressure_angle_deg = 90.0; }},
        GearCase{"model.gear_pair.pinion_inertia_kg_m2", [](GearPairSpec* g) { g->pinion_inertia_kg_m2 = 0.0; }},
        GearCase{"model.gear_pair.gear_inertia_kg_m2", [](GearPairSpec* g) { g->gear_inertia_kg_m2 = -1e-4; }},
        GearCase{"model.gear_pair.half_backlash_m", [](GearPairSpec* g) { g->half_backlash_m = kInf; }},
        GearCase{"model.gear_pair.half_backlash_m", [](GearPairSpec* g) { g->half_backlash_m = 0.0; }},
        GearCase{"model.gear_pair.mesh_stiffness_n_per_m", [](GearPairSpec* g) { g->mesh_stiffness_n_per_m = -1e8; }},
        GearCase{"model.gear_pair.damping_ratio", [](GearPairSpec* g) { g->damping_ratio = 1.0; }},
        GearCase{"model.gear_pair.damping_ratio", [](GearPairSpec* g) { g->damping_ratio = -0.01; }},
        GearCase{"model.gear_pair.damping_ratio", [](GearPairSpec* g) { g->damping_ratio = kNaN; }}),
    [](const auto& param_info) { return "case" + std::to_string(param_info.index); });

struct LoadingCase {
  std::string field;
  std::function<void(LoadingSpec*)> spoil;
};

class LoadingRejection : public ::testing::TestWithParam<LoadingCase> {};

TEST_P(LoadingRejection, NamesTheField) {
  LoadingSpec loading;
  GetParam().spoil(&loading);
  const auto violations =
      Violations([&] { ResolveModel(GearPairSpec{}, loading, DampingLaw::kLinear); });
  EXPECT_TRUE(Names(violations, GetParam().field)) << GetParam().field;
}

INSTANTIATE_TEST_SUITE_P(
    EveryForm, LoadingRejection,
    ::testing::Values(
        LoadingCase{"model.loading.forces.load_ratio", [](LoadingSpec* l) { l->load_ratio = 0.0; }},
        LoadingCase{"model.loading.forces.load_ratio", [](LoadingSpec* l) { l->load_ratio = kNaN; }},
        LoadingCase{"model.loading.forces.load_ratio", [](LoadingSpec* l) { l->load_ratio = -0.5; }},
        LoadingCase{"model.loading.forces.mean_force_n", [](LoadingSpec* l) { l->mean_force_n = kInf; }},
        LoadingCase{"model.loading.forces.mean_force_n", [](LoadingSpec* l) { l->mean_force_n = 0.0; l->load_ratio = 0.5; }},
        LoadingCase{"model.loading.forces.force_amplitude_n", [](LoadingSpec* l) { l->load_ratio = 0.5; l->force_amplitude_n = 100.0; }},
        LoadingCase{"model.loading.forces.force_amplitude_n", [](LoadingSpec* l) { l->force_amplitude_n = 0.0; }},
        LoadingCase{"model.loading.forces.force_amplitude_n", [](LoadingSpec* l) { l->force_amplitude_n = -5.0; }},
        LoadingCase{"model.loading.frequency_hz", [](LoadingSpec* l) { l->frequency_hz = 0.0; }},
        LoadingCase{"model.loading.frequency_hz", [](LoadingSpec* l) { l->frequency_hz = -20.0; }},
        LoadingCase{"model.loading.frequency_hz", [](LoadingSpec* l) { l->frequency_hz = 1e-9; }},
        LoadingCase{"model.loading.phase_rad", [](LoadingSpec* l) { l->phase_rad = kNaN; }},
        LoadingCase{"model.loading.forces.load_ratio", [](LoadingSpec* l) { l->torques = TorqueLoading{1, 1, 1, 1}; l->load_ratio = 0.5; }},
        LoadingCase{"model.loading.torques", [](LoadingSpec* l) { l->torques = TorqueLoading{5, 0, 3, 0}; }},
        LoadingCase{"model.loading.torques.load_mean_nm", [](LoadingSpec* l) { l->torques = TorqueLoading{5, 1, kNaN, 0}; }}),
    [](const auto& param_info) { return "case" + std::to_string(param_info.index); });

TEST(ModelResolution, ReportsEveryViolationAtOnce) {
  GearPairSpec gear;
  gear.module_mm = 0.0;
  gear.damping_ratio = 2.0;
  const auto violations = Violations([&] { ResolveModel(gear, LoadingSpec{}, DampingLaw::kNonlinear); });
  EXPECT_TRUE(Names(violations, "model.gear_pair.module_mm"));
  EXPECT_TRUE(Names(violations, "model.gear_pair.damping_ratio"));
  EXPECT_NE(std::string(InvalidInputError(violations).what()).find("[0, 1)"), std::string::npos);
}

TEST(ModelResolution, RejectsUndampedExcitationAtResonance) {
  GearPairSpec gear;
  gear.damping_ratio = 0.0;
  LoadingSpec loading;
  const Model at_defaults = ResolveModel(gear, loading, DampingLaw::kLinear).model;
  loading.frequency_hz = at_defaults.NaturalFrequency() / (2.0 * M_PI);
  EXPECT_TRUE(Names(Violations([&] { ResolveModel(gear, loading, DampingLaw::kLinear); }),
                    "model.loading.frequency_hz"));
}

TEST(ModelResolution, AcceptsZeroMeanForceWithAnAmplitude) {
  LoadingSpec loading;
  loading.mean_force_n = 0.0;
  loading.force_amplitude_n = 300.0;
  const Model model = ResolveModel(GearPairSpec{}, loading, DampingLaw::kNonlinear).model;
  EXPECT_EQ(model.mean_force_n, 0.0);
  EXPECT_EQ(model.force_amplitude_n, 300.0);
}

TEST(ModelResolution, NegativeMeanForceWithNegativeRatioLoadsTheCoastSide) {
  LoadingSpec loading;
  loading.mean_force_n = -600.0;
  loading.load_ratio = -0.5;
  const Model model = ResolveModel(GearPairSpec{}, loading, DampingLaw::kNonlinear).model;
  EXPECT_EQ(model.force_amplitude_n, 1200.0);
  EXPECT_EQ(model.LoadRatio(), -0.5);
}

// Eq. 5 and 6: F = (I_g R_p T_e + I_p R_g T_d) / (I_g R_p^2 + I_p R_g^2).
TEST(ModelResolution, TorquesResolveThroughEquationsFiveAndSix) {
  const GearPairSpec gear;
  const ResolvedModel base = ResolveModel(gear, LoadingSpec{}, DampingLaw::kNonlinear);
  const double rp = base.pinion_base_radius_m, rg = base.gear_base_radius_m;
  const double ip = gear.pinion_inertia_kg_m2, ig = gear.gear_inertia_kg_m2;
  const double denominator = ig * rp * rp + ip * rg * rg;
  LoadingSpec loading;
  loading.torques = TorqueLoading{12.0, 7.0, 3.0, -1.0};
  const Model model = ResolveModel(gear, loading, DampingLaw::kNonlinear).model;
  // Same expression evaluated in the same order: equal to the last bit or nearly.
  EXPECT_DOUBLE_EQ(model.mean_force_n, (ig * rp * 12.0 + ip * rg * 3.0) / denominator);
  EXPECT_DOUBLE_EQ(model.force_amplitude_n, (ig * rp * 7.0 - ip * rg * 1.0) / denominator);
  // Derived values the paper's data give (docs/model.md): R_p = 23.4923 mm, m_e = 0.0647943 kg.
  EXPECT_NEAR(rp, 23.4923e-3, 1e-7);
  EXPECT_NEAR(rg, 43.2259e-3, 1e-7);
  EXPECT_NEAR(base.model.mass_kg, 0.0647943, 1e-7);
  EXPECT_NEAR(base.model.damping_n_s_per_m, 254.547, 1e-3);
}

TEST(ModelResolution, NegativeTorqueAmplitudeShiftsThePhaseByHalfAPeriod) {
  LoadingSpec loading;
  loading.torques = TorqueLoading{10.0, -4.0, 0.0, 0.0};
  const Model model = ResolveModel(GearPairSpec{}, loading, DampingLaw::kNonlinear).model;
  EXPECT_GT(model.force_amplitude_n, 0.0);
  EXPECT_DOUBLE_EQ(model.phase_rad, M_PI);
}

TEST(SimulationOptionsValidation, RejectsEveryBadField) {
  const Model model = testing::PaperModel(0.5, DampingLaw::kNonlinear);
  CollectingSink sink;
  auto check = [&](const std::string& field, const std::function<void(SimulationOptions*)>& spoil) {
    SimulationOptions options;
    spoil(&options);
    EXPECT_TRUE(Names(Violations([&] { Simulate(model, options, &sink); }), field)) << field;
  };
  check("t_end_s", [](SimulationOptions* o) { o->t_end_s = 0.0; });
  check("t_end_s", [](SimulationOptions* o) { o->t_end_s = kNaN; });
  check("sample_dt_s", [](SimulationOptions* o) { o->sample_dt_s = -1e-3; });
  check("sample_times_s[1]", [](SimulationOptions* o) { o->sample_times_s = {0.02, 0.01}; });
  check("sample_times_s[0]", [](SimulationOptions* o) { o->sample_times_s = {1.0}; });
  check("model.initial_state.x_m", [](SimulationOptions* o) { o->initial_state.x_m = kInf; });
  check("model.solver.relative_tolerance", [](SimulationOptions* o) {
    o->solver.kind = SolverKind::kCvode;
    o->solver.cvode.relative_tolerance = 0.5;
  });
  check("chunk_samples", [](SimulationOptions* o) { o->block_size = 0; });
}

TEST(SimulationOptionsValidation, RejectsMoreForcingPeriodsThanCanBeCounted) {
  GearPairSpec gear;
  gear.mesh_stiffness_n_per_m = 1e30;
  LoadingSpec loading;
  loading.frequency_hz = 1e15;
  const Model model = ResolveModel(gear, loading, DampingLaw::kNonlinear).model;
  SimulationOptions options;
  options.t_end_s = 1e4;  // 1e19 periods
  EXPECT_TRUE(Names(Violations([&] { ValidateSimulation(model, options); }), "t_end_s"));
}

TEST(SteadyOptionsValidation, RejectsEveryBadField) {
  const Model model = testing::PaperModel(0.5, DampingLaw::kNonlinear);
  auto check = [&](const std::string& field, const std::function<void(SteadyStateOptions*)>& spoil) {
    SteadyStateOptions options;
    spoil(&options);
    EXPECT_TRUE(Names(Violations([&] { SolveSteadyState(model, options); }), field)) << field;
  };
  check("options.max_periods", [](SteadyStateOptions* o) { o->max_periods = 1; });
  check("options.max_multiplicity", [](SteadyStateOptions* o) { o->max_multiplicity = 0; });
  check("options.x_tolerance_m", [](SteadyStateOptions* o) { o->x_tolerance_m = -1.0; });
  check("options.samples_per_period", [](SteadyStateOptions* o) { o->samples_per_period = 0; });
  check("model.initial_state.v_m_s", [](SteadyStateOptions* o) { o->initial_state.v_m_s = kNaN; });
}

TEST(ModelValidation, RejectsAModelGivenDirectlyWithBadValues) {
  Model model = testing::PaperModel(0.5, DampingLaw::kNonlinear);
  model.mass_kg = -1.0;
  EXPECT_TRUE(Names(Violations([&] { ValidateModel(model); }), "resolved.mass_kg"));
  model = testing::PaperModel(0.5, DampingLaw::kNonlinear);
  model.damping_n_s_per_m = 1e9;  // overdamped: zeta >= 1
  EXPECT_TRUE(Names(Violations([&] { ValidateModel(model); }), "resolved.damping_n_s_per_m"));
}

TEST(SweepValidation, RejectsEmptyAxesNonFiniteValuesAndForcesWithTorques) {
  SweepSpec spec;
  EXPECT_TRUE(Names(Violations([&] { RunSweep(spec); }), "inner.values"));
  spec.inner.values = {0.5, kNaN};
  EXPECT_TRUE(Names(Violations([&] { RunSweep(spec); }), "inner.values[1]"));
  spec.inner = SweepAxis::List(SweepParameter::kPinionTeeth, {25.5});
  EXPECT_TRUE(Names(Violations([&] { RunSweep(spec); }), "inner.values[0]"));
  spec.inner = SweepAxis::List(SweepParameter::kGearTeeth, {4294967297.0});  // wraps as an int
  EXPECT_TRUE(Names(Violations([&] { RunSweep(spec); }), "inner.values[0]"));
  spec.inner = SweepAxis::List(SweepParameter::kMeanForce, {100.0});
  spec.loading.torques = TorqueLoading{1, 1, 0, 0};
  EXPECT_TRUE(Names(Violations([&] { RunSweep(spec); }), "inner.parameter"));
  spec = SweepSpec{};
  spec.inner = SweepAxis::List(SweepParameter::kLoadRatio, {0.5});
  spec.outer = SweepAxis::List(SweepParameter::kForceAmplitude, {100.0});  // both set F_p
  EXPECT_TRUE(Names(Violations([&] { RunSweep(spec); }), "outer.parameter"));
  spec.outer = SweepAxis::List(SweepParameter::kLoadRatio, {0.6});
  EXPECT_TRUE(Names(Violations([&] { RunSweep(spec); }), "outer.parameter"));
  spec = SweepSpec{};
  spec.inner.values = {0.5};
  spec.threads = 0;
  EXPECT_TRUE(Names(Violations([&] { RunSweep(spec); }), "threads"));
}

}  // namespace
}  // namespace gearrattle::core
