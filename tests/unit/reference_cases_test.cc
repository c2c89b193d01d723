// The exact solver against the independent reference results in
// tests/data/public_reference.json (see tests/data/README.md for their provenance).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "gearrattle/simulate.h"
#include "gearrattle/steady_state.h"
#include "test_support.h"

namespace gearrattle::core {
namespace {

using nlohmann::json;

struct ReferenceCase {
  std::string name;
  json data;
};

std::vector<ReferenceCase> ReferenceCases() {
  std::vector<ReferenceCase> cases;
  const json reference = testing::LoadReference();
  for (const json& c : reference["cases"]) cases.push_back({c["name"], c});
  return cases;
}

// Builds the model from the case's own parameters (not from our defaults).
Model ModelOf(const json& params) {
  GearPairSpec gear;
  gear.module_mm = params["module_mm"];
  gear.pinion_teeth = params["pinion_teeth"];
  gear.gear_teeth = params["gear_teeth"];
  gear.pinion_inertia_kg_m2 = params["pinion_inertia"];
  gear.gear_inertia_kg_m2 = params["gear_inertia"];
  gear.pressure_angle_deg = params["pressure_angle_deg"];
  gear.half_backlash_m = params["half_backlash_m"];
  gear.mesh_stiffness_n_per_m = params["mesh_stiffness"];
  gear.damping_ratio = params["damping_ratio"];
  LoadingSpec loading;
  loading.mean_force_n = params["mean_force"];
  loading.load_ratio = params["load_ratio"].get<double>();
  loading.frequency_hz = params["frequency_hz"];
  loading.phase_rad = params["phase_rad"];
  const DampingLaw law = *DampingLawFromString(params["damping"].get<std::string>());
  return ResolveModel(gear, loading, law).model;
}

class ReferenceCaseTest : public ::testing::TestWithParam<ReferenceCase> {};

TEST_P(ReferenceCaseTest, DerivedModelMatchesReference) {
  const json& c = GetParam().data;
  const Model model = ModelOf(c["params"]);
  // Same formulas evaluated in a different order: a few ulps.
  EXPECT_NEAR(model.mass_kg, c["derived"]["mass"].get<double>(), 1e-14 * model.mass_kg);
  EXPECT_NEAR(model.damping_n_s_per_m, c["derived"]["damping_coeff"].get<double>(),
              1e-13 * model.damping_n_s_per_m);
  EXPECT_DOUBLE_EQ(model.force_amplitude_n, c["derived"]["Fp"].get<double>());
}

TEST_P(ReferenceCaseTest, SteadyOrbitMatchesReference) {
  const json& c = GetParam().data;
  const json& expected = c["result"];
  const Model model = ModelOf(c["params"]);
  SteadyStateOptions options;
  options.initial_state = {c["params"]["x0_m"], c["params"]["v0_m_s"]};
  options.keep_orbit_samples = false;
  const SteadyStateResult r = SolveSteadyState(model, options);
  ASSERT_TRUE(r.converged()) << r.BriefReport();

  // Discrete outcomes must agree exactly.
  EXPECT_EQ(ToString(r.metrics.status), expected["status"].get<std::string>());
  EXPECT_EQ(r.multiplicity, expected["multiplicity"].get<int>());
  EXPECT_EQ(r.metrics.entries_driving, expected["entries_driving"].get<int>());
  EXPECT_EQ(r.metrics.entries_driven, expected["entries_driven"].get<int>());

  // Extremes of x: the bound of 1e-9 b. Both implementations locate switches
  // to a few ulps and evaluate closed forms, so they agree far below that (the
  // reference's own cross-check with DOP853 agrees within 7e-12 b).
  const double b = model.half_backlash_m;
  EXPECT_NEAR(r.metrics.x_max_m, expected["x_max_m"].get<double>(), 1e-9 * b);
  EXPECT_NEAR(r.metrics.x_min_m, expected["x_min_m"].get<double>(), 1e-9 * b);
  // Extremes of a, including one-sided limits at switches: 1e-6 relative (issue), the
  // acceleration being a second derivative located at a turning point of the jerk.
  const double a_max = expected["a_max_m_s2"];
  const double a_min = expected["a_min_m_s2"];
  EXPECT_NEAR(r.metrics.a_max_m_s2, a_max, 1e-6 * std::abs(a_max));
  EXPECT_NEAR(r.metrics.a_min_m_s2, a_min, 1e-6 * std::abs(a_min));

  // Strobe point: both maps converge to their fixed point to ~1e-17 m (their stopping
  // rule); a steady orbit is an attractor, so the fixed points agree to that order.
  ASSERT_FALSE(r.poincare_points.empty());
  EXPECT_NEAR(r.poincare_points.back().x_m, expected["strobe_x_m"].get<double>(), 1e-9 * b);
  EXPECT_NEAR(r.poincare_points.back().v_m_s, expected["strobe_v_m_s"].get<double>(),
              1e-9 * b * model.NaturalFrequency());
}

// Transient samples from the initial state at the reference's irregular times.
TEST_P(ReferenceCaseTest, TransientSamplesMatchReference) {
  const json& c = GetParam().data;
  const Model model = ModelOf(c["params"]);
  SimulationOptions options;
  options.initial_state = {c["params"]["x0_m"], c["params"]["v0_m_s"]};
  for (const json& s : c["samples"]) options.sample_times_s.push_back(s["t"]);
  options.t_end_s = options.sample_times_s.back();
  CollectingSink sink;
  const SimulationSummary summary = Simulate(model, options, &sink);
  ASSERT_EQ(summary.outcome, RunOutcome::kCompleted);
  ASSERT_EQ(sink.samples.size(), c["samples"].size());
  const double b = model.half_backlash_m;
  for (std::size_t i = 0; i < sink.samples.size(); ++i) {
    const json& s = c["samples"][i];
    EXPECT_EQ(sink.samples.t_s[i], s["t"].get<double>());
    // The reference's two methods agree on these samples within 4e-12 b; errors grow
    // through the transient's bounce trains, so allow 1e-9 b as for the extremes.
    EXPECT_NEAR(sink.samples.x_m[i], s["x"].get<double>(), 1e-9 * b) << "t = " << s["t"];
    EXPECT_NEAR(sink.samples.v_m_s[i], s["v"].get<double>(), 1e-9 * b * model.NaturalFrequency())
        << "t = " << s["t"];
  }
}

INSTANTIATE_TEST_SUITE_P(PublicReference, ReferenceCaseTest,
                         ::testing::ValuesIn(ReferenceCases()),
                         [](const auto& param_info) {
                           std::string name = param_info.param.name;
                           for (char& ch : name) {
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return name;
                         });

// Largest alpha in [lo, hi] for which `holds` is true, given holds(lo) && !holds(hi).
double Bisect(double lo, double hi, double tolerance, const std::function<bool(double)>& holds) {
  while (hi - lo > tolerance) {
    const double mid = 0.5 * (lo + hi);
    (holds(mid) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

ImpactStatus StatusAt(double alpha, DampingLaw law) {
  SteadyStateOptions options;
  options.keep_orbit_samples = false;
  options.samples_per_period = 16;
  return SolveSteadyState(testing::PaperModel(alpha, law, 50.0), options).metrics.status;
}

class ReferenceThresholdTest : public ::testing::TestWithParam<DampingLaw> {};

TEST_P(ReferenceThresholdTest, StatusThresholdsAt50HzMatchReference) {
  const DampingLaw law = GetParam();
  const json expected = testing::LoadReference()["thresholds"][std::string(ToString(law))];
  // The reference bisected to 2.4e-8; we bisect to 1e-8, so within the 1e-6
  // the two agree unless a status flips somewhere else in the bracket.
  const double alpha_double = Bisect(0.9, 1.0, 1e-8, [&](double alpha) {
    return StatusAt(alpha, law) == ImpactStatus::kDoubleSided;
  });
  EXPECT_NEAR(alpha_double, expected["alpha_double"].get<double>(), 1e-6);
  const double alpha_nonimpact = Bisect(0.999, 1.01, 1e-8, [&](double alpha) {
    return StatusAt(alpha, law) != ImpactStatus::kNonImpact;
  });
  EXPECT_NEAR(alpha_nonimpact, expected["alpha_nonimpact"].get<double>(), 1e-6);
  // The linear theory: contact is never lost iff alpha > H(r); the exact threshold
  // agrees with it to the bisection's resolution (the non-impact orbit is linear).
  const double h = testing::PaperModel(1.0, law, 50.0).LinearAmplification();
  EXPECT_NEAR(alpha_nonimpact, h, 1e-7);
}

INSTANTIATE_TEST_SUITE_P(BothDampingLaws, ReferenceThresholdTest,
                         ::testing::Values(DampingLaw::kNonlinear, DampingLaw::kLinear),
                         [](const auto& param_info) { return std::string(ToString(param_info.param)); });

}  // namespace
}  // namespace gearrattle::core
