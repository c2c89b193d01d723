// proto <-> core conversion (server/src/conversion.h): defaults, every field, enums,
// the oneof forms of the loading, and the proto field paths of violations.
#include "src/conversion.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "gearrattle/input_error.h"
#include "gearrattle/model.h"
#include "gearrattle/simulate.h"
#include "gearrattle/steady_state.h"
#include "gearrattle/sweep_parameter.h"
#include "gearrattle/trajectory.h"

namespace gearrattle::server {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The proto paths of the violations `action` throws, in order.
template <typename Action>
std::vector<std::string> ViolatedFields(Action action) {
  try {
    action();
  } catch (const core::InvalidInputError& error) {
    std::vector<std::string> fields;
    for (const ProtoFieldViolation& v : ToProtoViolations(error)) fields.push_back(v.field);
    return fields;
  }
  return {};
}

void ExpectSameModel(const core::Model& a, const core::Model& b) {
  EXPECT_EQ(a.mass_kg, b.mass_kg);
  EXPECT_EQ(a.half_backlash_m, b.half_backlash_m);
  EXPECT_EQ(a.stiffness_n_per_m, b.stiffness_n_per_m);
  EXPECT_EQ(a.damping_n_s_per_m, b.damping_n_s_per_m);
  EXPECT_EQ(a.mean_force_n, b.mean_force_n);
  EXPECT_EQ(a.force_amplitude_n, b.force_amplitude_n);
  EXPECT_EQ(a.omega_rad_s, b.omega_rad_s);
  EXPECT_EQ(a.phase_rad, b.phase_rad);
  EXPECT_EQ(a.damping_law, b.damping_law);
}

// ---------------------------------------------------------------------------------
// Defaults

TEST(ModelSpecConversion, AnEmptySpecTakesEveryCoreDefault) {
  const ModelInputs inputs = FromProto(v1::ModelSpec{});
  const core::GearPairSpec g;
  EXPECT_EQ(inputs.gear_pair.pinion_teeth, g.pinion_teeth);
  EXPECT_EQ(inputs.gear_pair.gear_teeth, g.gear_teeth);
  EXPECT_EQ(inputs.gear_pair.module_mm, g.module_mm);
  EXPECT_EQ(inputs.gear_pair.pressure_angle_deg, g.pressure_angle_deg);
  EXPECT_EQ(inputs.gear_pair.pinion_inertia_kg_m2, g.pinion_inertia_kg_m2);
  EXPECT_EQ(inputs.gear_pair.gear_inertia_kg_m2, g.gear_inertia_kg_m2);
  EXPECT_EQ(inputs.gear_pair.half_backlash_m, g.half_backlash_m);
  EXPECT_EQ(inputs.gear_pair.mesh_stiffness_n_per_m, g.mesh_stiffness_n_per_m);
  EXPECT_EQ(inputs.gear_pair.damping_ratio, g.damping_ratio);
  const core::LoadingSpec l;
  EXPECT_EQ(inputs.loading.mean_force_n, l.mean_force_n);
  EXPECT_FALSE(inputs.loading.load_ratio.has_value());  // core applies kDefaultLoadRatio
  EXPECT_FALSE(inputs.loading.force_amplitude_n.has_value());
  EXPECT_FALSE(inputs.loading.torques.has_value());
  EXPECT_EQ(inputs.loading.frequency_hz, l.frequency_hz);
  EXPECT_EQ(inputs.loading.phase_rad, l.phase_rad);
  EXPECT_EQ(inputs.damping_law, core::DampingLaw::kNonlinear);
  EXPECT_EQ(inputs.initial_state.x_m, 0.0);
  EXPECT_EQ(inputs.initial_state.v_m_s, 0.0);
  const core::SolverOptions s;
  EXPECT_EQ(inputs.solver.kind, s.kind);
  EXPECT_EQ(inputs.solver.cvode.method, s.cvode.method);
  EXPECT_EQ(inputs.solver.cvode.relative_tolerance, s.cvode.relative_tolerance);
  EXPECT_EQ(inputs.solver.cvode.absolute_tolerance_m, s.cvode.absolute_tolerance_m);
}

TEST(ModelSpecConversion, AnEmptySpecResolvesToTheCoreDefaultModel) {
  const ResolvedInputs resolved = ResolveModelSpec(v1::ModelSpec{});
  core::LoadingSpec loading;
  loading.load_ratio = core::kDefaultLoadRatio;
  const core::ResolvedModel expected =
      core::ResolveModel(core::GearPairSpec{}, loading, core::DampingLaw::kNonlinear);
  ExpectSameModel(resolved.resolved.model, expected.model);
  EXPECT_EQ(resolved.resolved.pinion_base_radius_m, expected.pinion_base_radius_m);
}

TEST(ModelSpecConversion, TheDescribedDefaultsResolveLikeAnEmptySpec) {
  const v1::ModelSpec defaults = DefaultModelSpec();
  EXPECT_TRUE(defaults.gear_pair().has_damping_ratio());
  EXPECT_TRUE(defaults.loading().forces().has_load_ratio());
  EXPECT_TRUE(defaults.solver().has_relative_tolerance());
  ExpectSameModel(ResolveModelSpec(defaults).resolved.model,
                  ResolveModelSpec(v1::ModelSpec{}).resolved.model);
}

TEST(SteadyOptionsConversion, UnsetOptionsTakeCoreDefaultsAndTheOrbitIsAlwaysKept) {
  const core::SteadyStateOptions out = ToSteadyStateOptions(v1::SteadyOptions{}, ModelInputs{});
  const core::SteadyStateOptions defaults;
  EXPECT_EQ(out.max_periods, defaults.max_periods);
  EXPECT_EQ(out.max_multiplicity, defaults.max_multiplicity);
  EXPECT_EQ(out.x_tolerance_m, 0.0);
  EXPECT_EQ(out.samples_per_period, defaults.samples_per_period);
  EXPECT_TRUE(out.keep_orbit_samples);
  EXPECT_EQ(DefaultSteadyOptions().x_tolerance_m(), defaults.EffectiveTolerance());
}

// ---------------------------------------------------------------------------------
// Every field

TEST(ModelSpecConversion, EveryGearPairFieldIsMapped) {
  v1::ModelSpec spec;
  v1::GearPair* g = spec.mutable_gear_pair();
  g->set_pinion_teeth(21);
  g->set_gear_teeth(43);
  g->set_module_mm(3.5);
  g->set_pressure_angle_deg(25.0);
  g->set_pinion_inertia_kg_m2(2e-4);
  g->set_gear_inertia_kg_m2(3e-4);
  g->set_half_backlash_m(70e-6);
  g->set_mesh_stiffness_n_per_m(2e8);
  g->set_damping_ratio(0.07);
  const core::GearPairSpec out = FromProto(spec).gear_pair;
  EXPECT_EQ(out.pinion_teeth, 21);
  EXPECT_EQ(out.gear_teeth, 43);
  EXPECT_EQ(out.module_mm, 3.5);
  EXPECT_EQ(out.pressure_angle_deg, 25.0);
  EXPECT_EQ(out.pinion_inertia_kg_m2, 2e-4);
  EXPECT_EQ(out.gear_inertia_kg_m2, 3e-4);
  EXPECT_EQ(out.half_backlash_m, 70e-6);
  EXPECT_EQ(out.mesh_stiffness_n_per_m, 2e8);
  EXPECT_EQ(out.damping_ratio, 0.07);
}

TEST(ModelSpecConversion, ExplicitZerosAreKeptRatherThanDefaulted) {
  v1::ModelSpec spec;
  spec.mutable_gear_pair()->set_damping_ratio(0.0);
  spec.mutable_loading()->set_phase_rad(0.0);
  spec.mutable_loading()->mutable_forces()->set_mean_force_n(0.0);
  spec.mutable_loading()->mutable_forces()->set_force_amplitude_n(100.0);
  const ModelInputs inputs = FromProto(spec);
  EXPECT_EQ(inputs.gear_pair.damping_ratio, 0.0);
  EXPECT_EQ(inputs.loading.mean_force_n, 0.0);
}

TEST(ModelSpecConversion, InitialStateAndSolverSettingsAreMapped) {
  v1::ModelSpec spec;
  spec.mutable_initial_state()->set_x_m(1e-5);
  spec.mutable_initial_state()->set_v_m_s(-0.01);
  spec.mutable_solver()->set_kind(v1::SOLVER_KIND_CVODE);
  spec.mutable_solver()->set_cvode_method(v1::CVODE_METHOD_BDF);
  spec.mutable_solver()->set_relative_tolerance(1e-8);
  spec.mutable_solver()->set_absolute_tolerance_m(1e-14);
  spec.set_damping(v1::DAMPING_LAW_LINEAR);
  const ModelInputs inputs = FromProto(spec);
  EXPECT_EQ(inputs.initial_state.x_m, 1e-5);
  EXPECT_EQ(inputs.initial_state.v_m_s, -0.01);
  EXPECT_EQ(inputs.solver.kind, core::SolverKind::kCvode);
  EXPECT_EQ(inputs.solver.cvode.method, core::CvodeMethod::kBdf);
  EXPECT_EQ(inputs.solver.cvode.relative_tolerance, 1e-8);
  EXPECT_EQ(inputs.solver.cvode.absolute_tolerance_m, 1e-14);
  EXPECT_EQ(inputs.damping_law, core::DampingLaw::kLinear);

  const core::SteadyStateOptions steady = ToSteadyStateOptions(v1::SteadyOptions{}, inputs);
  EXPECT_EQ(steady.solver.kind, core::SolverKind::kCvode);
  EXPECT_EQ(steady.initial_state.v_m_s, -0.01);
}

TEST(SteadyOptionsConversion, EverySetOptionIsMapped) {
  v1::SteadyOptions options;
  options.set_max_periods(300);
  options.set_max_multiplicity(4);
  options.set_x_tolerance_m(1e-15);
  options.set_samples_per_period(64);
  const core::SteadyStateOptions out = ToSteadyStateOptions(options, ModelInputs{});
  EXPECT_EQ(out.max_periods, 300);
  EXPECT_EQ(out.max_multiplicity, 4);
  EXPECT_EQ(out.x_tolerance_m, 1e-15);
  EXPECT_EQ(out.samples_per_period, 64);
}

TEST(SimulateRequestConversion, EveryFieldIsMappedAndChunkSamplesDefaults) {
  v1::SimulateRequest request;
  request.mutable_model()->mutable_initial_state()->set_x_m(2e-5);
  request.set_t_end_s(0.25);
  request.set_sample_dt_s(1e-3);
  request.add_sample_times_s(0.0105);
  request.add_sample_times_s(0.2);
  request.set_omit_events(true);
  const ModelInputs inputs = FromProto(request.model());
  core::SimulationOptions out = ToSimulationOptions(request, inputs, 4096);
  EXPECT_EQ(out.t_end_s, 0.25);
  EXPECT_EQ(out.sample_dt_s, 1e-3);
  EXPECT_THAT(out.sample_times_s, ElementsAre(0.0105, 0.2));
  EXPECT_FALSE(out.report_events);
  EXPECT_EQ(out.block_size, 4096u);
  EXPECT_EQ(out.initial_state.x_m, 2e-5);

  request.set_chunk_samples(100);
  request.set_omit_events(false);
  out = ToSimulationOptions(request, inputs, 4096);
  EXPECT_EQ(out.block_size, 100u);
  EXPECT_TRUE(out.report_events);
}

// ---------------------------------------------------------------------------------
// Enums and oneof forms

TEST(ModelSpecConversion, UnspecifiedEnumsTakeTheirDefaults) {
  v1::ModelSpec spec;
  spec.set_damping(v1::DAMPING_LAW_UNSPECIFIED);
  spec.mutable_solver()->set_kind(v1::SOLVER_KIND_UNSPECIFIED);
  const ModelInputs inputs = FromProto(spec);
  EXPECT_EQ(inputs.damping_law, core::DampingLaw::kNonlinear);
  EXPECT_EQ(inputs.solver.kind, core::SolverKind::kExact);
  EXPECT_EQ(inputs.solver.cvode.method, core::CvodeMethod::kAdams);
}

TEST(ModelSpecConversion, UnknownEnumValuesAreRejectedByField) {
  v1::ModelSpec spec;
  spec.set_damping(static_cast<v1::DampingLaw>(7));
  spec.mutable_solver()->set_kind(static_cast<v1::SolverKind>(9));
  spec.mutable_solver()->set_cvode_method(static_cast<v1::CvodeMethod>(3));
  EXPECT_THAT(ViolatedFields([&] { FromProto(spec); }),
              ElementsAre("model.damping", "model.solver.kind", "model.solver.cvode_method"));
}

TEST(EnumConversion, CoreEnumsMapToTheirProtoValues) {
  EXPECT_EQ(ToProto(core::DampingLaw::kLinear), v1::DAMPING_LAW_LINEAR);
  EXPECT_EQ(ToProto(core::DampingLaw::kNonlinear), v1::DAMPING_LAW_NONLINEAR);
  EXPECT_EQ(ToProto(core::SolverKind::kCvode), v1::SOLVER_KIND_CVODE);
  EXPECT_EQ(ToProto(core::ImpactStatus::kNoContact), v1::IMPACT_STATUS_NO_CONTACT);
  EXPECT_EQ(ToProto(core::ImpactStatus::kNonImpact), v1::IMPACT_STATUS_NON_IMPACT);
  EXPECT_EQ(ToProto(core::ImpactStatus::kSingleSidedDriving),
            v1::IMPACT_STATUS_SINGLE_SIDED_DRIVING);
  EXPECT_EQ(ToProto(core::ImpactStatus::kSingleSidedDriven), v1::IMPACT_STATUS_SINGLE_SIDED_DRIVEN);
  EXPECT_EQ(ToProto(core::ImpactStatus::kDoubleSided), v1::IMPACT_STATUS_DOUBLE_SIDED);
  EXPECT_EQ(ToProto(core::SteadyOutcome::kConverged), v1::STEADY_OUTCOME_CONVERGED);
  EXPECT_EQ(ToProto(core::SteadyOutcome::kNotConverged), v1::STEADY_OUTCOME_NOT_CONVERGED);
  EXPECT_EQ(ToProto(core::SteadyOutcome::kSolverFailure), v1::STEADY_OUTCOME_SOLVER_FAILURE);
  EXPECT_EQ(ToProto(core::SteadyOutcome::kCancelled), v1::STEADY_OUTCOME_CANCELLED);
  EXPECT_EQ(ToProto(core::RunOutcome::kCompleted), v1::RUN_OUTCOME_COMPLETED);
  EXPECT_EQ(ToProto(core::RunOutcome::kCancelled), v1::RUN_OUTCOME_CANCELLED);
  EXPECT_EQ(ToProto(core::RunOutcome::kSolverFailure), v1::RUN_OUTCOME_SOLVER_FAILURE);
  EXPECT_EQ(ToProto(core::ContactSide::kDriving), v1::CONTACT_SIDE_DRIVING);
  EXPECT_EQ(ToProto(core::ContactSide::kDriven), v1::CONTACT_SIDE_DRIVEN);
}

TEST(LoadingConversion, EachOneofFormReachesCore) {
  v1::ModelSpec spec;
  spec.mutable_loading()->mutable_forces()->set_mean_force_n(300.0);
  spec.mutable_loading()->mutable_forces()->set_load_ratio(0.25);
  ModelInputs inputs = FromProto(spec);
  EXPECT_EQ(inputs.loading.mean_force_n, 300.0);
  EXPECT_EQ(inputs.loading.load_ratio, 0.25);
  EXPECT_EQ(ResolveModelSpec(spec).resolved.model.force_amplitude_n, 1200.0);

  spec.mutable_loading()->mutable_forces()->set_force_amplitude_n(50.0);  // replaces load_ratio
  inputs = FromProto(spec);
  EXPECT_FALSE(inputs.loading.load_ratio.has_value());
  EXPECT_EQ(inputs.loading.force_amplitude_n, 50.0);

  v1::ModelSpec torques;
  v1::Torques* t = torques.mutable_loading()->mutable_torques();
  t->set_driving_mean_nm(20.0);
  t->set_driving_amplitude_nm(10.0);
  t->set_load_mean_nm(15.0);
  t->set_load_amplitude_nm(5.0);
  inputs = FromProto(torques);
  ASSERT_TRUE(inputs.loading.torques.has_value());
  EXPECT_EQ(inputs.loading.torques->driving_mean_nm, 20.0);
  EXPECT_EQ(inputs.loading.torques->driving_amplitude_nm, 10.0);
  EXPECT_EQ(inputs.loading.torques->load_mean_nm, 15.0);
  EXPECT_EQ(inputs.loading.torques->load_amplitude_nm, 5.0);
  EXPECT_GT(ResolveModelSpec(torques).resolved.model.force_amplitude_n, 0.0);
}

TEST(LoadingConversion, TorquesReplaceTheForcesInTheOneofForm) {
  // A mean force and torques cannot both reach the server: they are alternatives of
  // Loading.form, so the later one set replaces the other (the clients refuse both).
  v1::ModelSpec spec;
  spec.mutable_loading()->mutable_forces()->set_mean_force_n(600.0);
  spec.mutable_loading()->mutable_torques()->set_driving_amplitude_nm(1.0);
  EXPECT_FALSE(spec.loading().has_forces());
  const ModelInputs inputs = FromProto(spec);
  EXPECT_TRUE(inputs.loading.torques.has_value());
}

TEST(ChannelConversion, EmptyChannelsSelectEveryColumnAndAListSelectsOnlyItsOwn) {
  const ChannelSelection all = ToChannelSelection({});
  EXPECT_TRUE(all.x && all.v && all.a && all.damping_force && all.stiffness_force && all.region);
  v1::SimulateRequest request;
  request.add_channels(v1::CHANNEL_X);
  request.add_channels(v1::CHANNEL_REGION);
  const ChannelSelection some = ToChannelSelection(request.channels());
  EXPECT_TRUE(some.x && some.region);
  EXPECT_FALSE(some.v || some.a || some.damping_force || some.stiffness_force);

  request.add_channels(v1::CHANNEL_UNSPECIFIED);
  EXPECT_THAT(ViolatedFields([&] { ToChannelSelection(request.channels()); }),
              ElementsAre("channels[2]"));
}

TEST(SweepConversion, AxesRangesSelectionAndContinuationReachCore) {
  v1::SweepRequest request;
  request.mutable_inner()->set_parameter(v1::SWEEP_PARAMETER_DAMPING_RATIO);
  request.mutable_inner()->add_values(0.01);
  request.mutable_inner()->add_values(0.1);
  request.mutable_outer()->set_parameter(v1::SWEEP_PARAMETER_X0_M);
  request.mutable_outer()->mutable_range()->set_start(0.0);
  request.mutable_outer()->mutable_range()->set_stop(1e-5);
  request.mutable_outer()->mutable_range()->set_steps(3);
  request.set_continuation(v1::CONTINUATION_BACKWARD);
  v1::IndexRange* range = request.add_points();
  range->set_begin(2);
  range->set_end(6);
  const core::SweepSpec spec = ToSweepSpec(request, ModelInputs{});
  EXPECT_EQ(spec.inner.parameter, core::SweepParameter::kDampingRatio);
  EXPECT_THAT(spec.inner.values, ElementsAre(0.01, 0.1));
  ASSERT_TRUE(spec.outer.has_value());
  EXPECT_EQ(spec.outer->parameter, core::SweepParameter::kInitialX);
  ASSERT_TRUE(spec.outer->range.has_value());
  EXPECT_EQ(spec.outer->range->steps, 3u);
  EXPECT_EQ(spec.continuation, core::ContinuationDirection::kBackward);
  ASSERT_EQ(spec.points.size(), 1u);
  EXPECT_EQ(spec.points[0].begin, 2u);
  EXPECT_TRUE(HasOuterAxis(request));
  EXPECT_FALSE(HasOuterAxis(v1::SweepRequest{}));
}

// The proto's parameter names are core's: every value maps, none is listed here.
TEST(SweepConversion, EverySweepParameterOfTheProtoHasItsCoreTwin) {
  const google::protobuf::EnumDescriptor* type = v1::SweepParameter_descriptor();
  EXPECT_EQ(static_cast<std::size_t>(type->value_count() - 1), core::AllSweepParameters().size());
  EXPECT_EQ(SweepParameterNames().size(), core::AllSweepParameters().size());
  for (int i = 0; i < type->value_count(); ++i) {
    if (type->value(i)->number() == 0) continue;
    v1::SweepRequest request;
    request.mutable_inner()->set_parameter(static_cast<v1::SweepParameter>(type->value(i)->number()));
    const core::SweepSpec spec = ToSweepSpec(request, ModelInputs{});
    EXPECT_EQ(core::ToString(spec.inner.parameter), SweepParameterNames()[static_cast<std::size_t>(i - 1)]);
  }
}

TEST(SweepConversion, UnknownParametersAndContinuationsNameTheirFields) {
  v1::SweepRequest request;  // inner parameter UNSPECIFIED
  request.mutable_outer()->set_parameter(static_cast<v1::SweepParameter>(99));
  request.set_continuation(static_cast<v1::Continuation>(5));
  EXPECT_THAT(ViolatedFields([&] { ToSweepSpec(request, ModelInputs{}); }),
              ElementsAre("inner.parameter", "outer.parameter", "continuation"));
}

// ---------------------------------------------------------------------------------
// Error field paths

// Core names its violations after the API, and conversion passes them on unchanged; a
// derived quantity moves into the description, after the input it comes from.
TEST(ViolationFieldPaths, CoreViolationsPassThroughAndDerivedQuantitiesLeadTheDescription) {
  core::ViolationCollector v;
  v.Add("model.gear_pair.module_mm", "nan", "finite");
  v.AddDerived("model.loading.frequency_hz", "w / w_n", "2000", "at most 1000");
  try {
    v.ThrowIfAny();
    FAIL() << "nothing thrown";
  } catch (const core::InvalidInputError& error) {
    const auto violations = ToProtoViolations(error);
    ASSERT_EQ(violations.size(), 2u);
    EXPECT_EQ(violations[0].field, "model.gear_pair.module_mm");
    EXPECT_EQ(violations[0].description, "is nan; must be finite");
    EXPECT_EQ(violations[1].field, "model.loading.frequency_hz");
    EXPECT_EQ(violations[1].description, "w / w_n is 2000; must be at most 1000");
    v1::InvalidPoint point;
    ToProto(error.violations(), &point);
    ASSERT_EQ(point.violations_size(), 2);
    EXPECT_EQ(point.violations(1).derived(), "w / w_n");
    EXPECT_EQ(point.violations(1).description(), "is 2000; must be at most 1000");
  }
}

TEST(ViolationFieldPaths, AFrequencyFarAboveResonanceNamesTheFrequencyAndTheRatio) {
  v1::ModelSpec spec;
  spec.mutable_loading()->set_frequency_hz(1e9);
  try {
    ResolveModelSpec(spec);
    FAIL() << "nothing thrown";
  } catch (const core::InvalidInputError& error) {
    ASSERT_EQ(error.violations().size(), 1u);
    EXPECT_EQ(error.violations()[0].field, "model.loading.frequency_hz");
    EXPECT_FALSE(error.violations()[0].derived.empty());
  }
}

TEST(ViolationFieldPaths, EachBadModelInputNamesItsProtoField) {
  auto resolve_fields = [](auto&& mutate) {
    v1::ModelSpec spec;
    mutate(&spec);
    return ViolatedFields([&] { ResolveModelSpec(spec); });
  };
  EXPECT_THAT(resolve_fields([](v1::ModelSpec* s) { s->mutable_gear_pair()->set_module_mm(kNaN); }),
              ElementsAre("model.gear_pair.module_mm"));
  EXPECT_THAT(resolve_fields([](v1::ModelSpec* s) {
                s->mutable_gear_pair()->set_mesh_stiffness_n_per_m(-1e8);
              }),
              ElementsAre("model.gear_pair.mesh_stiffness_n_per_m"));
  EXPECT_THAT(
      resolve_fields([](v1::ModelSpec* s) { s->mutable_gear_pair()->set_damping_ratio(1.0); }),
      ElementsAre("model.gear_pair.damping_ratio"));
  EXPECT_THAT(
      resolve_fields([](v1::ModelSpec* s) { s->mutable_loading()->set_frequency_hz(0.0); }),
      ElementsAre("model.loading.frequency_hz"));
  EXPECT_THAT(resolve_fields([](v1::ModelSpec* s) {
                s->mutable_loading()->mutable_forces()->set_load_ratio(0.0);
              }),
              ElementsAre("model.loading.forces.load_ratio"));
  EXPECT_THAT(resolve_fields([](v1::ModelSpec* s) {
                s->mutable_loading()->mutable_torques()->set_load_mean_nm(kNaN);
              }),
              ElementsAre("model.loading.torques.load_mean_nm"));
}

TEST(ViolationFieldPaths, SimulationAndSteadyOptionsNameTheirProtoFields) {
  const ResolvedInputs resolved = ResolveModelSpec(v1::ModelSpec{});
  v1::SimulateRequest request;
  request.set_t_end_s(0.0);
  request.set_sample_dt_s(-1.0);
  const core::SimulationOptions options = ToSimulationOptions(request, resolved.inputs, 4096);
  EXPECT_THAT(ViolatedFields([&] { ValidateSimulation(resolved.resolved.model, options); }),
              ElementsAre("t_end_s", "sample_dt_s"));

  request.set_t_end_s(1.0);
  request.set_sample_dt_s(0.0);
  EXPECT_NO_THROW(ValidateSimulation(resolved.resolved.model,
                                     ToSimulationOptions(request, resolved.inputs, 4096)));

  v1::SteadyOptions steady;
  steady.set_max_periods(1);
  steady.set_samples_per_period(0);
  EXPECT_THAT(ViolatedFields([&] {
                core::SolveSteadyState(resolved.resolved.model,
                                       ToSteadyStateOptions(steady, resolved.inputs));
              }),
              ElementsAre("options.max_periods", "options.samples_per_period"));
}

// ---------------------------------------------------------------------------------
// core -> proto

TEST(ResultConversion, TheResolvedModelCarriesEveryDerivedQuantity) {
  v1::ModelSpec spec;
  spec.mutable_initial_state()->set_x_m(1e-6);
  spec.mutable_solver()->set_kind(v1::SOLVER_KIND_CVODE);
  const ResolvedInputs resolved = ResolveModelSpec(spec);
  v1::ResolvedModel out;
  ToProto(resolved, &out);
  const core::Model& m = resolved.resolved.model;
  EXPECT_EQ(out.mass_kg(), m.mass_kg);
  EXPECT_EQ(out.half_backlash_m(), m.half_backlash_m);
  EXPECT_EQ(out.stiffness_n_per_m(), m.stiffness_n_per_m);
  EXPECT_EQ(out.damping_n_s_per_m(), m.damping_n_s_per_m);
  EXPECT_EQ(out.mean_force_n(), m.mean_force_n);
  EXPECT_EQ(out.force_amplitude_n(), m.force_amplitude_n);
  EXPECT_EQ(out.omega_rad_s(), m.omega_rad_s);
  EXPECT_EQ(out.phase_rad(), m.phase_rad);
  EXPECT_EQ(out.damping(), v1::DAMPING_LAW_NONLINEAR);
  EXPECT_EQ(out.natural_frequency_rad_s(), m.NaturalFrequency());
  EXPECT_EQ(out.period_s(), m.Period());
  EXPECT_EQ(out.load_ratio(), m.LoadRatio());
  EXPECT_EQ(out.linear_amplification(), m.LinearAmplification());
  EXPECT_EQ(out.pinion_base_radius_m(), resolved.resolved.pinion_base_radius_m);
  EXPECT_EQ(out.gear_base_radius_m(), resolved.resolved.gear_base_radius_m);
  EXPECT_EQ(out.initial_state().x_m(), 1e-6);
  EXPECT_EQ(out.solver(), v1::SOLVER_KIND_CVODE);
}

TEST(ResultConversion, ASteadyStateResultIsCopiedFieldForField) {
  const core::Model model = ResolveModelSpec(v1::ModelSpec{}).resolved.model;
  core::SteadyStateOptions options;
  options.samples_per_period = 64;
  const core::SteadyStateResult result = core::SolveSteadyState(model, options);
  ASSERT_TRUE(result.converged());
  v1::SteadyResult out;
  ToProto(result, &out);
  EXPECT_EQ(out.outcome(), v1::STEADY_OUTCOME_CONVERGED);
  EXPECT_TRUE(out.converged());
  EXPECT_EQ(out.periods_to_converge(), result.periods_to_converge);
  EXPECT_EQ(out.multiplicity(), result.multiplicity);
  ASSERT_EQ(out.strobe_cycle_x_m_size(), static_cast<int>(result.poincare_points.size()));
  EXPECT_EQ(out.strobe_cycle_x_m(0), result.poincare_points[0].x_m);
  EXPECT_EQ(out.strobe().v_m_s(), result.poincare_points.back().v_m_s);
  const core::OrbitMetrics& m = result.metrics;
  const v1::OrbitMetrics& pm = out.metrics();
  EXPECT_EQ(pm.status(), ToProto(m.status));
  EXPECT_EQ(pm.orbit_duration_s(), m.duration_s);
  EXPECT_EQ(pm.entries_driving(), m.entries_driving);
  EXPECT_EQ(pm.entries_driven(), m.entries_driven);
  EXPECT_EQ(pm.impact_velocities_driving_m_s_size(),
            static_cast<int>(m.impact_velocities_driving_m_s.size()));
  EXPECT_EQ(pm.fraction_driving_contact(), m.fraction_driving_contact);
  EXPECT_EQ(pm.fraction_free_flight(), m.fraction_free_flight);
  EXPECT_EQ(pm.fraction_driven_contact(), m.fraction_driven_contact);
  EXPECT_EQ(pm.x_max_m(), m.x_max_m);
  EXPECT_EQ(pm.x_min_m(), m.x_min_m);
  EXPECT_EQ(pm.a_max_m_s2(), m.a_max_m_s2);
  EXPECT_EQ(pm.a_min_m_s2(), m.a_min_m_s2);
  EXPECT_EQ(pm.x_rms_m(), m.x_rms_m);
  EXPECT_EQ(pm.a_rms_m_s2(), m.a_rms_m_s2);
  EXPECT_EQ(pm.peak_damping_force_n(), m.peak_damping_force_n);
  EXPECT_EQ(pm.peak_stiffness_force_n(), m.peak_stiffness_force_n);
  EXPECT_EQ(out.statistics().segments(), result.statistics.segments);
  EXPECT_EQ(out.wall_time_s(), result.wall_time_s);

  v1::OrbitDetail detail;
  ToProto(result, /*with_samples=*/false, &detail);
  ASSERT_EQ(detail.x_envelope_size(), static_cast<int>(m.x_envelope.size()));
  if (!m.x_envelope.empty()) {
    EXPECT_EQ(detail.x_envelope(0).value(), m.x_envelope[0].value);
  }
  EXPECT_EQ(detail.a_envelope_size(), static_cast<int>(m.a_envelope.size()));
  EXPECT_EQ(detail.events_size(), static_cast<int>(result.orbit_events.size()));
  EXPECT_EQ(detail.samples().t_s_size(), 0);
  ToProto(result, /*with_samples=*/true, &detail);
  ASSERT_EQ(detail.samples().t_s_size(), static_cast<int>(result.orbit.size()));
  EXPECT_EQ(detail.samples().x_m(3), result.orbit.x_m[3]);
  EXPECT_EQ(detail.samples().region_size(), static_cast<int>(result.orbit.size()));
}

TEST(ResultConversion, SamplesAppendByRangeAndChannel) {
  core::SampleBlock block;
  for (int i = 0; i < 5; ++i) {
    block.push_back({0.1 * i, 1.0 * i, 2.0 * i, 3.0 * i, 4.0 * i, 5.0 * i,
                     i % 2 == 0 ? core::Region::kDrivenContact : core::Region::kDrivingContact});
  }
  v1::SampleColumns out;
  ChannelSelection channels{false, true, false, false, false, true};
  AppendSamples(block, 1, 3, channels, &out);
  AppendSamples(block, 3, 4, channels, &out);
  EXPECT_THAT(out.t_s(), ElementsAre(0.1, 0.2, 0.30000000000000004));
  EXPECT_THAT(out.v_m_s(), ElementsAre(2.0, 4.0, 6.0));
  EXPECT_THAT(out.region(), ElementsAre(1, -1, 1));
  EXPECT_TRUE(out.x_m().empty());
  EXPECT_TRUE(out.a_m_s2().empty());

  core::ContactEvent event{0.25, core::ContactSide::kDriven, core::ContactTransition::kLeave, -0.5};
  v1::ContactEvent e;
  ToProto(event, &e);
  EXPECT_EQ(e.t_s(), 0.25);
  EXPECT_EQ(e.side(), v1::CONTACT_SIDE_DRIVEN);
  EXPECT_FALSE(e.enter());
  EXPECT_EQ(e.v_m_s(), -0.5);
}

TEST(ResultConversion, ASimulationSummaryIsCopiedFieldForField) {
  core::SimulationSummary summary;
  summary.outcome = core::RunOutcome::kSolverFailure;
  summary.message = "boom";
  summary.t_reached_s = 0.5;
  summary.final_state = {1e-5, 2e-3};
  summary.samples_written = 12;
  summary.events_written = 3;
  summary.statistics.segments = 7;
  summary.wall_time_s = 0.01;
  v1::SimulateSummary out;
  ToProto(summary, &out);
  EXPECT_EQ(out.outcome(), v1::RUN_OUTCOME_SOLVER_FAILURE);
  EXPECT_EQ(out.message(), "boom");
  EXPECT_EQ(out.t_reached_s(), 0.5);
  EXPECT_EQ(out.final_state().x_m(), 1e-5);
  EXPECT_EQ(out.final_state().v_m_s(), 2e-3);
  EXPECT_EQ(out.samples(), 12u);
  EXPECT_EQ(out.events(), 3u);
  EXPECT_EQ(out.statistics().segments(), 7);
  EXPECT_EQ(out.statistics().steps(), -1);
  EXPECT_EQ(out.wall_time_s(), 0.01);
}

}  // namespace
}  // namespace gearrattle::server
