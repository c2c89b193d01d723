// A gearbox re-run compared with its reference, on canned `gearbox --json` lines: each
// gear and the totals are cases of their own, gears are matched by name whatever order
// the server streams them in, and each gear's tolerances take its own backlash.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cli/check/case_check.h"
#include "reference_text.h"

namespace gearrattle::cli {
namespace {

// A gearbox of two loose gears as `gearbox --json` prints it (other keys omitted).
Json GearLine(const std::string& name, double half_backlash_m, double x_max_m) {
  Json line = Json::object();
  line["name"] = name;
  line["status"] = "double_sided";
  line["entries_driving"] = 3;
  line["x_max_m"] = x_max_m;
  line["impact_velocity_rms_m_s"] = 0.02;
  line["impact_energy_rate_w"] = 4e-4;
  line["input_power_w"] = 0.15;
  line["dissipated_power_w"] = 0.15;
  line["rattle_index"] = 86.0;
  line["cache_key"] = "key-" + name;
  line["resolved"] = Json::parse(R"({"half_backlash_m": 0, "natural_frequency_rad_s": 4e4})");
  line["resolved"]["half_backlash_m"] = half_backlash_m;
  return line;
}

Json TotalLine() {
  return Json::parse(R"({"total": true, "gears": 2, "converged": 2, "impact_rate_hz": 1800.0,
                         "impact_energy_rate_w": 8e-4, "input_power_w": 0.3,
                         "dissipated_power_w": 0.3, "rattle_index": 89.0,
                         "loudest_gear": "third"})");
}

Json Lines() {
  return Json::array({GearLine("third", 50e-6, 5.2e-05), GearLine("fifth", 80e-6, 8.4e-05),
                      TotalLine()});
}

// The reference pinned from Lines(), as `gearrattle pin` writes it.
ReferenceCase Pinned() {
  Json document = Json::parse(R"({"cases": [{"name": "idle", "kind": "gearbox",
                                             "params": {"gears": []}}]})");
  document["cases"][0]["expected"] = Lines();
  for (Json& line : document["cases"][0]["expected"]) {
    line.erase("cache_key");
    line.erase("resolved");
  }
  return testing::LoadText(document.dump()).cases.at(0);
}

std::vector<CaseResult> Compare(const Json& rerun) {
  KindRun run{rerun, {}};
  run.context.half_backlash_m = 50e-6;  // the run's fallback scales, unused by the gears
  run.context.natural_frequency_rad_s = 1.0;
  return CompareRun(Pinned(), run, 1.0);
}

std::vector<std::string> Names(const std::vector<CaseResult>& results) {
  std::vector<std::string> names;
  for (const CaseResult& result : results) names.push_back(result.name);
  return names;
}

std::vector<std::string> FailingFields(const CaseResult& result) {
  std::vector<std::string> fields;
  for (const FieldComparison& row : result.fields) {
    if (row.verdict == FieldComparison::Verdict::kMismatch) fields.push_back(row.field);
  }
  return fields;
}

TEST(GearboxComparison, EachGearAndTheTotalIsACaseOfItsOwnAndTheSameRunPasses) {
  const std::vector<CaseResult> results = Compare(Lines());
  EXPECT_EQ(Names(results), (std::vector<std::string>{"idle/third", "idle/fifth", "idle/total"}));
  for (const CaseResult& result : results) {
    EXPECT_EQ(result.outcome(), CaseResult::Outcome::kPassed) << result.name;
    EXPECT_STREQ(result.kind.c_str(), "gearbox");
    EXPECT_GT(result.compared, 0) << result.name;
    for (const FieldComparison& row : result.fields) {
      EXPECT_NE(row.field, "name");   // the key of the part, not a result
      EXPECT_NE(row.field, "total");
    }
  }
}

TEST(GearboxComparison, GearsAreMatchedByNameNotByTheOrderTheyArrive) {
  const Json lines = Lines();
  const Json reordered = Json::array({lines[1], lines[0], lines[2]});
  for (const CaseResult& result : Compare(reordered)) {
    EXPECT_EQ(result.outcome(), CaseResult::Outcome::kPassed) << result.name;
  }
}

TEST(GearboxComparison, AMovedGearFailsItsOwnCaseNamingTheField) {
  Json rerun = Lines();
  rerun[1]["x_max_m"] = 8.4e-05 * (1 + 1e-6);
  const std::vector<CaseResult> results = Compare(rerun);
  ASSERT_EQ(results.size(), 3u);
  EXPECT_EQ(results[0].outcome(), CaseResult::Outcome::kPassed);
  EXPECT_EQ(results[1].outcome(), CaseResult::Outcome::kFailed);
  EXPECT_EQ(FailingFields(results[1]), std::vector<std::string>{"x_max_m"});
  EXPECT_EQ(results[2].outcome(), CaseResult::Outcome::kPassed);
  EXPECT_NE(results[1].Summary().find("x_max_m"), std::string::npos);
}

TEST(GearboxComparison, EachGearsXToleranceIsOneBillionthOfItsOwnBacklash) {
  const std::vector<CaseResult> results = Compare(Lines());
  const auto tolerance_of_x_max = [](const CaseResult& result) {
    for (const FieldComparison& row : result.fields) {
      if (row.field == "x_max_m") return row.tolerance;
    }
    return std::string();
  };
  EXPECT_EQ(tolerance_of_x_max(results[0]), "<= 5e-14 (1e-09 b)");
  EXPECT_EQ(tolerance_of_x_max(results[1]), "<= 8e-14 (1e-09 b)");
}

TEST(GearboxComparison, AChangedTotalFailsTheTotalCase) {
  Json rerun = Lines();
  rerun[2]["impact_energy_rate_w"] = 8e-4 * (1 + 1e-5);  // beyond 1e-6 relative
  rerun[2]["loudest_gear"] = "fifth";
  const std::vector<CaseResult> results = Compare(rerun);
  ASSERT_EQ(results.size(), 3u);
  EXPECT_EQ(FailingFields(results[2]),
            (std::vector<std::string>{"impact_energy_rate_w", "loudest_gear"}));
}

TEST(GearboxComparison, AGearMissingFromTheRerunOrNewInItIsAMismatchOfItsOwn) {
  const Json lines = Lines();
  Json extra = GearLine("reverse", 60e-6, 6e-05);
  const std::vector<CaseResult> results = Compare(Json::array({lines[0], extra, lines[2]}));
  EXPECT_EQ(Names(results), (std::vector<std::string>{"idle/third", "idle/fifth", "idle/total",
                                                      "idle/reverse"}));
  ASSERT_EQ(results[1].fields.size(), 1u);
  EXPECT_EQ(results[1].fields[0].field, "(gear)");
  EXPECT_EQ(results[1].fields[0].got, "(not in the re-run)");
  EXPECT_EQ(results[1].outcome(), CaseResult::Outcome::kFailed);
  ASSERT_EQ(results[3].fields.size(), 1u);
  EXPECT_EQ(results[3].fields[0].expected, "(not in the reference)");
  EXPECT_EQ(results[3].outcome(), CaseResult::Outcome::kFailed);
}

TEST(GearboxComparison, PowersThatTheBalanceMakesEqualShareOneBound) {
  Json rerun = Lines();
  // 1e-9 of max(input, dissipated) = 1.5e-10 W: a difference of 1e-10 W agrees, 1e-9 not.
  rerun[0]["input_power_w"] = 0.15 + 1e-10;
  EXPECT_EQ(Compare(rerun)[0].outcome(), CaseResult::Outcome::kPassed);
  rerun[0]["input_power_w"] = 0.15 + 1e-9;
  EXPECT_EQ(FailingFields(Compare(rerun)[0]), std::vector<std::string>{"input_power_w"});
}

}  // namespace
}  // namespace gearrattle::cli
