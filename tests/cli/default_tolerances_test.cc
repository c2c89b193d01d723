// The default tolerances of each kind as check applies them: which rule a field meets,
// the bound it resolves to in its row, and a reference file's tolerance over both.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "cli/check/comparison.h"
#include "cli/check/default_tolerances.h"
#include "cli/check/result_kind.h"
#include "cli/errors.h"

namespace gearrattle::cli {
namespace {

// The comparison row of `field` when `expected` and `got` differ only there.
FieldComparison CompareOne(const ResultKind& kind, const Json& expected, const std::string& field,
                           const Json& got_value, const Json& overrides = Json::object(),
                           ToleranceContext context = {50e-6, 4e4, 7000.0, 1.0}) {
  Json got = expected;
  got[field] = got_value;
  const std::vector<FieldComparison> rows =
      CompareFields(expected, got, kind.RulesFor(expected, context, overrides));
  for (const FieldComparison& row : rows) {
    if (row.field == field || row.field == field + "[0]") return row;
  }
  ADD_FAILURE() << field << " was not compared";
  return {};
}

const ResultKind& Kind(const char* name) { return KindNamed(name, "test"); }

// lyapunov --json of a chaotic attractor (alpha 0.3, 1 kHz), the keys that matter here.
Json Chaotic() {
  return Json::parse(R"({"verdict": "chaotic", "exponents": [1134.8, -3316.3],
                         "exponent_uncertainty": [4.05, 4.29], "periods_averaged": 10000,
                         "contact_fraction": 0.5553, "lyapunov_max": 1134.8,
                         "strobe_x_m": [3.1e-05], "final_state_x_m": 3.06e-05})");
}

TEST(AttractorTolerances, ChaoticExponentsAgreeWithinTenLambdaOverRootNOfAveraging) {
  // 10 |lambda_1| / sqrt(10^4) = 113.48 1/s, wider than 3 uncertainties (12.15).
  const Json expected = Chaotic();
  EXPECT_EQ(
      CompareOne(Kind("lyapunov"), expected, "exponents", Json::array({1134.8 + 113.0, -3316.3}))
          .verdict,
      FieldComparison::Verdict::kOk);
  EXPECT_EQ(
      CompareOne(Kind("lyapunov"), expected, "exponents", Json::array({1134.8 + 114.0, -3316.3}))
          .verdict,
      FieldComparison::Verdict::kMismatch);
}

TEST(AttractorTolerances, ChaoticExponentsUseThreeUncertaintiesWhereTheyAreWider) {
  Json expected = Chaotic();
  expected["exponent_uncertainty"] = Json::array({50.0, 50.0});  // 3 u = 150 > 113.48
  const FieldComparison row =
      CompareOne(Kind("lyapunov"), expected, "lyapunov_max", 1134.8 + 149.0);
  EXPECT_EQ(row.verdict, FieldComparison::Verdict::kOk) << row.tolerance;
}

TEST(AttractorTolerances, AShorterAverageHasAWiderBound) {
  Json expected = Chaotic();
  expected["periods_averaged"] = 500;  // 10 |lambda_1| / sqrt(500) = 507.5 1/s
  EXPECT_EQ(CompareOne(Kind("bifurcation"), expected, "lyapunov_max", 1134.8 + 500.0).verdict,
            FieldComparison::Verdict::kOk);
  EXPECT_EQ(CompareOne(Kind("bifurcation"), expected, "lyapunov_max", 1134.8 + 510.0).verdict,
            FieldComparison::Verdict::kMismatch);
}

TEST(AttractorTolerances, AChaoticTrajectorysPointsAndUncertaintyAreNotCompared) {
  const Json expected = Chaotic();
  for (const char* field : {"strobe_x_m", "final_state_x_m", "exponent_uncertainty"}) {
    EXPECT_EQ(CompareOne(Kind("lyapunov"), expected, field, Json::array({1.0})).verdict,
              FieldComparison::Verdict::kNotComparable)
        << field;
  }
  // ... but the verdict is, exactly.
  EXPECT_EQ(CompareOne(Kind("lyapunov"), expected, "verdict", "quasi_periodic").verdict,
            FieldComparison::Verdict::kMismatch);
}

TEST(AttractorTolerances, AChaoticContactFractionAgreesWithinOneOverRootN) {
  const Json expected = Chaotic();
  EXPECT_EQ(CompareOne(Kind("lyapunov"), expected, "contact_fraction", 0.5553 + 0.0099).verdict,
            FieldComparison::Verdict::kOk);
  EXPECT_EQ(CompareOne(Kind("lyapunov"), expected, "contact_fraction", 0.5553 + 0.0101).verdict,
            FieldComparison::Verdict::kMismatch);
}

TEST(AttractorTolerances, APeriodicAttractorIsComparedAsAnOrbitToOneBillionth) {
  Json expected = Chaotic();
  expected["verdict"] = "periodic";
  expected["multiplicity"] = 1;
  EXPECT_EQ(CompareOne(Kind("lyapunov"), expected, "lyapunov_max", 1134.8 * (1 + 2e-9)).verdict,
            FieldComparison::Verdict::kMismatch);
  EXPECT_EQ(
      CompareOne(Kind("lyapunov"), expected, "strobe_x_m", Json::array({3.1e-05 * (1 + 2e-9)}))
          .verdict,
      FieldComparison::Verdict::kMismatch);
  EXPECT_EQ(
      CompareOne(Kind("lyapunov"), expected, "strobe_x_m", Json::array({3.1e-05 * (1 + 5e-10)}))
          .verdict,
      FieldComparison::Verdict::kOk);
}

TEST(BranchTolerances, AnEventPointHasEveryNumericBoundAHundredTimesWider) {
  // value: 1e-9 |B - A| = 7e-6 Hz at an ordinary point, 7e-4 Hz at an event.
  Json point = Json::parse(R"({"value": 5000.0, "event": null, "x_max_m": 6e-05})");
  EXPECT_EQ(CompareOne(Kind("continue"), point, "value", 5000.0 + 1e-5).verdict,
            FieldComparison::Verdict::kMismatch);
  point["event"] = "fold";
  EXPECT_EQ(CompareOne(Kind("continue"), point, "value", 5000.0 + 1e-5).verdict,
            FieldComparison::Verdict::kOk);
  EXPECT_EQ(CompareOne(Kind("continue"), point, "value", 5000.0 + 1e-3).verdict,
            FieldComparison::Verdict::kMismatch);
  // The event itself is exact: a fold found elsewhere is a mismatch.
  EXPECT_EQ(CompareOne(Kind("continue"), point, "event", nullptr).verdict,
            FieldComparison::Verdict::kMismatch);
}

TEST(SteadyTolerances, XIsBoundedInBacklashAndAccelerationsRelatively) {
  const Json orbit =
      Json::parse(R"({"x_max_m": 6.8e-05, "a_max_m_s2": 2500.0, "entries_driving": 7})");
  // 1e-9 b = 5e-14 m.
  EXPECT_EQ(CompareOne(Kind("steady"), orbit, "x_max_m", 6.8e-05 + 4e-14).verdict,
            FieldComparison::Verdict::kOk);
  EXPECT_EQ(CompareOne(Kind("steady"), orbit, "x_max_m", 6.8e-05 + 6e-14).verdict,
            FieldComparison::Verdict::kMismatch);
  EXPECT_EQ(CompareOne(Kind("steady"), orbit, "a_max_m_s2", 2500.0 * (1 + 9e-7)).verdict,
            FieldComparison::Verdict::kOk);
  EXPECT_EQ(CompareOne(Kind("steady"), orbit, "entries_driving", 8).verdict,
            FieldComparison::Verdict::kMismatch);
}

TEST(SteadyTolerances, AFileToleranceReplacesTheDefaultAndTheScaleWidensIt) {
  const Json orbit = Json::parse(R"({"x_max_m": 6.8e-05})");
  const Json overrides = Json::parse(R"({"x_max_m": {"abs": 1e-12}})");
  EXPECT_EQ(CompareOne(Kind("steady"), orbit, "x_max_m", 6.8e-05 + 9e-13, overrides).verdict,
            FieldComparison::Verdict::kOk);
  EXPECT_EQ(CompareOne(Kind("steady"), orbit, "x_max_m", 6.8e-05 + 2e-12, overrides).verdict,
            FieldComparison::Verdict::kMismatch);
  EXPECT_EQ(CompareOne(Kind("steady"), orbit, "x_max_m", 6.8e-05 + 2e-12, overrides,
                       {50e-6, 4e4, 0.0, 3.0})
                .verdict,
            FieldComparison::Verdict::kOk);
  EXPECT_THROW(CompareOne(Kind("steady"), orbit, "x_max_m", 0.0, Json::parse(R"({"x_max_m": -1})")),
               UsageError);
}

TEST(SteadyTolerances, ArraysAreComparedByElementAndTheirLengthsExactly) {
  const Json orbit = Json::parse(R"({"impact_velocities_driving_m_s": [0.1, 0.2]})");
  Json got = orbit;
  got["impact_velocities_driving_m_s"] = Json::array({0.1});
  const std::vector<FieldComparison> rows = CompareFields(
      orbit, got, Kind("steady").RulesFor(orbit, {50e-6, 4e4, 0.0, 1.0}, Json::object()));
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].field, "impact_velocities_driving_m_s (length)");
  EXPECT_EQ(rows[0].verdict, FieldComparison::Verdict::kMismatch);
}

TEST(SteadyTolerances, ALogModulusIsAsGoodAsItsMultiplierBesideTheLargest) {
  // |mu_1| = 0.48, |mu_2| = 3.2e-14 (the second gear of examples/gearbox/idle_5speed.json):
  // ln|mu_1| to 1e-9 (1 + 1) = 2e-9; ln|mu_2| to 1e-9 (1 + 1.5e13), no digit at all.
  const Json orbit =
      Json::parse(R"({"floquet_log_moduli": [-0.7292963829168242, -31.06897451857155]})");
  Json got = orbit;
  got["floquet_log_moduli"][1] = -31.06917429881945;  // measured from a start 1e-12 m away
  const ComparisonRules rules =
      Kind("steady").RulesFor(orbit, {50e-6, 4e4, 0.0, 1.0}, Json::object());
  std::vector<FieldComparison> rows = CompareFields(orbit, got, rules);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].verdict, FieldComparison::Verdict::kOk) << rows[1].tolerance;
  got["floquet_log_moduli"][0] = -0.7292963829168242 + 3e-9;
  rows = CompareFields(orbit, got, rules);
  EXPECT_EQ(rows[0].verdict, FieldComparison::Verdict::kMismatch) << rows[0].tolerance;
}

TEST(SteadyTolerances, ATrajectoryThatDidNotSettleIsComparedByItsOutcomeAlone) {
  const Json unsettled = Json::parse(R"({"outcome": "not_converged", "converged": false,
      "status": "double_sided", "entries_driving": 6, "x_max_m": 6.8e-05})");
  EXPECT_EQ(CompareOne(Kind("steady"), unsettled, "outcome", "converged").verdict,
            FieldComparison::Verdict::kMismatch);
  for (const char* field : {"status", "entries_driving", "x_max_m"}) {
    EXPECT_EQ(CompareOne(Kind("steady"), unsettled, field, 7).verdict,
              FieldComparison::Verdict::kNotComparable)
        << field;
  }
}

// Averaged metrics (metrics_basis averaged) are compared within 4 sqrt(2) of their own
// standard error; what has no error of its own stays not compared.
TEST(SteadyTolerances, AveragedMetricsAgreeWithinTheirOwnUncertainty) {
  const Json averaged = Json::parse(R"({"outcome": "not_converged", "converged": false,
      "metrics_basis": "averaged", "averaged_periods": 1000,
      "impact_energy_rate_w": 235.0, "impact_energy_rate_w_uncertainty": 2.0,
      "x_max_m": 6.8e-05})");
  const double bound = 4.0 * std::sqrt(2.0) * 2.0;
  EXPECT_EQ(CompareOne(Kind("steady"), averaged, "impact_energy_rate_w", 235.0 + 0.99 * bound).verdict,
            FieldComparison::Verdict::kOk);
  EXPECT_EQ(CompareOne(Kind("steady"), averaged, "impact_energy_rate_w", 235.0 + 1.01 * bound).verdict,
            FieldComparison::Verdict::kMismatch);
  EXPECT_EQ(CompareOne(Kind("steady"), averaged, "x_max_m", 7e-05).verdict,
            FieldComparison::Verdict::kNotComparable);
}

TEST(GearboxTotalTolerances, SumsWithAGearThatDidNotSettleAreNotComparedButTheCountsAre) {
  const ResultKind& gearbox = Kind("gearbox");
  const auto compare = [&](const Json& total, const char* field, const Json& value) {
    ComparisonRules rules = gearbox.RulesFor(total, {50e-6, 4e4, 0.0, 1.0}, Json::object());
    rules.defaults = &GearboxTotalTolerances();
    Json got = total;
    got[field] = value;
    for (const FieldComparison& row : CompareFields(total, got, rules)) {
      if (row.field == field) return row.verdict;
    }
    return FieldComparison::Verdict::kSkipped;
  };
  Json total = Json::parse(R"({"total": true, "gears": 5, "included": 5, "converged": 4,
      "impact_energy_rate_w": 0.1334, "rattle_index": 111.25, "loudest_gear": "1st"})");
  EXPECT_EQ(compare(total, "impact_energy_rate_w", 0.1322),
            FieldComparison::Verdict::kNotComparable);
  EXPECT_EQ(compare(total, "loudest_gear", "2nd"), FieldComparison::Verdict::kNotComparable);
  EXPECT_EQ(compare(total, "converged", 3), FieldComparison::Verdict::kMismatch);
  // With the averaged gear's standard error, the sum is compared within 4 sqrt(2) of it.
  Json averaged = total;
  averaged["metrics_basis"] = "averaged";
  averaged["impact_energy_rate_w_uncertainty"] = 1e-4;
  EXPECT_EQ(compare(averaged, "impact_energy_rate_w", 0.1334 + 5e-4), FieldComparison::Verdict::kOk);
  EXPECT_EQ(compare(averaged, "impact_energy_rate_w", 0.1334 + 6e-4), FieldComparison::Verdict::kMismatch);
  total["converged"] = 5;  // every gear settled: the sums are compared
  EXPECT_EQ(compare(total, "impact_energy_rate_w", 0.1334 * (1 + 2e-6)),
            FieldComparison::Verdict::kMismatch);
  EXPECT_EQ(compare(total, "loudest_gear", "2nd"), FieldComparison::Verdict::kMismatch);
}

// steady --system --json of a two-coordinate system (the keys that matter here).
Json SystemSteady() {
  return Json::parse(R"({"outcome": "converged", "converged": true, "multiplicity": 1,
      "strobe_state": [-5e-05, -1e-04, 0.004, 0.0075],
      "strobe_cycle": [[-5e-05, -1e-04, 0.004, 0.0075]],
      "grazing_margin": 2e-06, "input_power_w": 4.3e-03, "dissipated_power_w": 4.3e-03,
      "coordinates": [{"name": "idler", "max": -4.9e-05, "min": -5.1e-05, "rms": 5e-05,
                       "fourier_amplitudes": [5e-05, 2e-07, 7e-21]}],
      "clearances": [{"name": "mesh", "entries_upper": 1, "entries_lower": 0,
                      "contact_fraction_upper": 0.4, "impact_velocity_max": 0.02,
                      "dissipated_power_w": 2.5e-03}]})");
}

// The verdict of `field` (a path as check names it) when the re-run differs there.
FieldComparison::Verdict CompareSystem(const std::string& pointer, const Json& value,
                                       const std::string& field) {
  const Json expected = SystemSteady();
  Json got = expected;
  got[Json::json_pointer(pointer)] = value;
  const ResultKind& kind = Kind("system_steady");
  for (const FieldComparison& row :
       CompareFields(expected, got, kind.RulesFor(expected, {}, Json::object()))) {
    if (row.field == field) return row.verdict;
  }
  ADD_FAILURE() << field << " was not compared";
  return FieldComparison::Verdict::kSkipped;
}

TEST(SystemSteadyTolerances, AStrobeStatesLengthsAndRatesHaveScalesOfTheirOwn) {
  using Verdict = FieldComparison::Verdict;
  // q entries within 1e-9 of the largest |q| (1e-4), q' entries of the largest |q'|.
  EXPECT_EQ(CompareSystem("/strobe_state/0", -5e-05 + 0.9e-13, "strobe_state[0]"), Verdict::kOk);
  EXPECT_EQ(CompareSystem("/strobe_state/0", -5e-05 + 1.1e-13, "strobe_state[0]"), Verdict::kMismatch);
  EXPECT_EQ(CompareSystem("/strobe_state/2", 0.004 + 7e-12, "strobe_state[2]"), Verdict::kOk);
  EXPECT_EQ(CompareSystem("/strobe_state/2", 0.004 + 8e-12, "strobe_state[2]"), Verdict::kMismatch);
  // The cycle's entries by their place in the state, not by the cycle's row.
  EXPECT_EQ(CompareSystem("/strobe_cycle/0/3", 0.0075 + 7e-12, "strobe_cycle[0][3]"), Verdict::kOk);
  EXPECT_EQ(CompareSystem("/strobe_cycle/0/1", -1e-04 + 2e-13, "strobe_cycle[0][1]"), Verdict::kMismatch);
  // A grazing margin in the strobe points' lengths.
  EXPECT_EQ(CompareSystem("/grazing_margin", 2e-06 + 0.9e-13, "grazing_margin"), Verdict::kOk);
  EXPECT_EQ(CompareSystem("/grazing_margin", 2e-06 + 1.1e-13, "grazing_margin"), Verdict::kMismatch);
}

TEST(SystemSteadyTolerances, CoordinatesAndClearancesAreComparedFieldByField) {
  using Verdict = FieldComparison::Verdict;
  // A coordinate's values within 1e-9 of its largest excursion (5.1e-5), small orders too.
  EXPECT_EQ(CompareSystem("/coordinates/0/rms", 5e-05 + 5e-14, "coordinates[0].rms"), Verdict::kOk);
  EXPECT_EQ(CompareSystem("/coordinates/0/rms", 5e-05 + 6e-14, "coordinates[0].rms"), Verdict::kMismatch);
  EXPECT_EQ(CompareSystem("/coordinates/0/fourier_amplitudes/2", 4e-14,
                          "coordinates[0].fourier_amplitudes[2]"),
            Verdict::kOk);
  EXPECT_EQ(CompareSystem("/coordinates/0/name", "other", "coordinates[0].name"), Verdict::kMismatch);
  // Counts exactly; a clearance's dissipation in the system's input power (4.3e-3).
  EXPECT_EQ(CompareSystem("/clearances/0/entries_upper", 2, "clearances[0].entries_upper"),
            Verdict::kMismatch);
  EXPECT_EQ(CompareSystem("/clearances/0/dissipated_power_w", 2.5e-03 + 4e-12,
                          "clearances[0].dissipated_power_w"),
            Verdict::kOk);
  EXPECT_EQ(CompareSystem("/clearances/0/dissipated_power_w", 2.5e-03 + 5e-12,
                          "clearances[0].dissipated_power_w"),
            Verdict::kMismatch);
  EXPECT_EQ(CompareSystem("/clearances/0/impact_velocity_max", 0.02 + 3e-11,
                          "clearances[0].impact_velocity_max"),
            Verdict::kMismatch);
}

TEST(SystemSteadyTolerances, ANestedObjectThatLostAFieldIsAMismatch) {
  const Json expected = SystemSteady();
  Json got = expected;
  got["coordinates"][0].erase("rms");
  const ResultKind& kind = Kind("system_steady");
  bool found = false;
  for (const FieldComparison& row :
       CompareFields(expected, got, kind.RulesFor(expected, {}, Json::object()))) {
    if (row.field != "coordinates[0].rms") continue;
    found = true;
    EXPECT_EQ(row.verdict, FieldComparison::Verdict::kMismatch);
  }
  EXPECT_TRUE(found);
}

TEST(SystemAttractorTolerances, StatesAreBoundedInTheirScalesWhenPeriodicAndNotComparedOtherwise) {
  using Verdict = FieldComparison::Verdict;
  Json expected = Json::parse(R"({"verdict": "periodic", "exponents": [-50.0, -90.0, -300.0, -310.0],
      "final_state": [-5e-05, -1e-04, 0.004, 0.0075],
      "strobe_states": [[-5e-05, -1e-04, 0.004, 0.0075]]})");
  const ResultKind& kind = Kind("system_lyapunov");
  auto verdict = [&](const Json& row, const std::string& pointer, double value,
                     const std::string& field) {
    Json got = row;
    got[Json::json_pointer(pointer)] = value;
    for (const FieldComparison& c : CompareFields(row, got, kind.RulesFor(row, {}, Json::object()))) {
      if (c.field == field) return c.verdict;
    }
    ADD_FAILURE() << field << " was not compared";
    return Verdict::kSkipped;
  };
  // Periodic: q' entries within 1e-9 of the largest |q'| (0.0075), q within 1e-9 of 1e-4.
  EXPECT_EQ(verdict(expected, "/final_state/2", 0.004 + 7e-12, "final_state[2]"), Verdict::kOk);
  EXPECT_EQ(verdict(expected, "/final_state/2", 0.004 + 8e-12, "final_state[2]"), Verdict::kMismatch);
  EXPECT_EQ(verdict(expected, "/strobe_states/0/0", -5e-05 + 2e-13, "strobe_states[0][0]"),
            Verdict::kMismatch);
  // Chaotic: the states go anywhere on the attractor, so they are not compared.
  expected["verdict"] = "chaotic";
  EXPECT_EQ(verdict(expected, "/final_state/2", 0.1, "final_state"), Verdict::kNotComparable);
}

TEST(KindTable, EveryRuleOfEveryKindSaysWhy) {
  for (const ResultKind& kind : ResultKinds()) {
    std::vector<const std::vector<ToleranceRule>*> tables = {&kind.tolerances()};
    if (kind.summary_tolerances != nullptr) tables.push_back(&kind.summary_tolerances());
    for (const std::vector<ToleranceRule>* table : tables) {
      ASSERT_FALSE(table->empty()) << kind.name;
      EXPECT_EQ(table->back().match, ToleranceRule::Match::kAny)
          << kind.name << ": a last rule for other numbers";
      for (const ToleranceRule& rule : *table) {
        EXPECT_GT(rule.reason.size(), 20u) << kind.name << " " << rule.FieldsDescription();
      }
    }
  }
}

}  // namespace
}  // namespace gearrattle::cli
