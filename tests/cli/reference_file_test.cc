// Reading reference files: the project's format, saved --json outputs of every kind (lines
// that belong to one result joined into one case), and the errors that stop a check
// before anything is sent.
#include <gtest/gtest.h>

#include <string>

#include "cli/check/case_check.h"
#include "cli/check/reference_file.h"
#include "cli/errors.h"
#include "reference_text.h"

namespace gearrattle::cli {
namespace {

namespace v1 = gearrattle::v1;
using testing::LoadText;

// Two continue --json lines of one branch, then a line of another (other params).
constexpr const char* kTwoBranches =
    R"({"index":0,"value":2000.0,"event":null,"x_max_m":5.7e-05,"kind":"continue","params":{"load_ratio":5}}
{"index":1,"value":2010.0,"event":"fold","x_max_m":5.8e-05,"kind":"continue","params":{"load_ratio":5}}
{"index":0,"value":2000.0,"event":null,"x_max_m":6.1e-05,"kind":"continue","params":{"load_ratio":6}}
)";

TEST(ReferenceFile, BranchLinesSharingParamsAreOneCaseOfPoints) {
  const ReferenceFile file = LoadText(kTwoBranches, "branch.jsonl");
  ASSERT_EQ(file.cases.size(), 2u);
  EXPECT_EQ(file.cases[0].name, "branch");
  EXPECT_EQ(file.cases[1].name, "branch#2");
  EXPECT_STREQ(file.cases[0].kind->name, "continue");
  ASSERT_EQ(file.cases[0].expected.size(), 2u);
  // What describes the run is not expected: the index (the comparison names the place),
  // the kind, the params.
  const Json& point = file.cases[0].expected[1];
  EXPECT_FALSE(point.contains("index"));
  EXPECT_FALSE(point.contains("params"));
  EXPECT_EQ(point["event"], "fold");
  EXPECT_EQ(file.cases[1].expected.size(), 1u);
}

// A gearbox run: a line per gear (each with its whole request), then the totals; the next
// gearbox starts after them.
constexpr const char* kTwoGearboxes =
    R"({"index":0,"name":"first","x_max_m":5e-05,"cache_key":"a","params":{"load_ratio":0.5,"half_backlash_m":6e-05,"max_periods":500}}
{"index":1,"name":"second","x_max_m":4e-05,"cache_key":"b","params":{"load_ratio":0.7,"half_backlash_m":5e-05,"max_periods":500}}
{"total":true,"gears":2,"rattle_index":80.0}
{"index":0,"name":"first","x_max_m":5e-05,"params":{"load_ratio":0.5}}
{"total":true,"gears":1,"rattle_index":70.0}
)";

TEST(ReferenceFile, GearboxLinesUpToTheTotalAreOneCaseKeepingTheGearNames) {
  const ReferenceFile file = LoadText(kTwoGearboxes, "idle.jsonl");
  ASSERT_EQ(file.cases.size(), 2u);
  EXPECT_STREQ(file.cases[0].kind->name, "gearbox");
  EXPECT_EQ(file.cases[0].name, "idle");
  ASSERT_EQ(file.cases[0].expected.size(), 3u);
  EXPECT_EQ(file.cases[0].expected[0]["name"], "first");  // the key of the part
  EXPECT_FALSE(file.cases[0].expected[0].contains("cache_key"));
  EXPECT_FALSE(file.cases[0].expected[0].contains("index"));
  EXPECT_EQ(file.cases[0].expected[2]["total"], true);
  EXPECT_EQ(file.cases[1].name, "idle#2");
  EXPECT_EQ(file.cases[1].expected.size(), 2u);
}

TEST(ReferenceFile, SavedGearboxLinesPinTheirGearboxFile) {
  const ReferenceFile file = LoadText(kTwoGearboxes, "idle.jsonl");
  // The gears' own requests, the steady options (one set for the call) in "common".
  EXPECT_EQ(file.cases[0].params, Json::parse(R"({"common": {"max_periods": 500}, "gears": [
      {"name": "first", "load_ratio": 0.5, "half_backlash_m": 6e-05},
      {"name": "second", "load_ratio": 0.7, "half_backlash_m": 5e-05}]})"));
  const Request request = ReadRequest(file.cases[0]);
  const auto& gearbox = static_cast<const v1::GearboxRequest&>(*request);
  ASSERT_EQ(gearbox.gears_size(), 2);
  EXPECT_EQ(gearbox.gears(1).name(), "second");
  EXPECT_EQ(gearbox.gears(1).model().gear_pair().half_backlash_m(), 5e-05);
  EXPECT_EQ(gearbox.options().max_periods(), 500);
}

TEST(ReferenceFile, SteadyAndSweepOutputsWithoutAKindAreToldApartByShape) {
  const ReferenceFile file = LoadText(
      R"({"index":0,"inner_index":0,"parameter":"load_ratio","load_ratio":0.5,"value":0.5,"valid":true,"status":"double_sided","params":{"load_ratio":0.5}}
{"status":"double_sided","x_max_m":6.8e-05,"cache_key":"k","params":{"load_ratio":0.5}}
)",
      "mixed.jsonl");
  ASSERT_EQ(file.cases.size(), 2u);
  EXPECT_STREQ(file.cases[0].kind->name, "sweep");
  EXPECT_EQ(file.cases[0].expected, Json::parse(R"({"status":"double_sided"})"));
  EXPECT_STREQ(file.cases[1].kind->name, "steady");
  EXPECT_EQ(file.cases[1].expected, Json::parse(R"({"status":"double_sided","x_max_m":6.8e-05})"));
}

TEST(ReferenceFile, ProjectCasesAreSteadyUnlessTheyNameTheirKind) {
  const ReferenceFile file = LoadText(R"({"pinned": {"model_version": "m1"},
      "tolerances": {"x_max_m": 1e-12},
      "cases": [
        {"name": "a", "params": {"load_ratio": 0.5}, "expected": {"status": "double_sided"},
         "tolerances": {"x_min_m": "exact"}},
        {"name": "b", "kind": "lyapunov", "params": {}, "expected": {"verdict": "chaotic"}}]})");
  ASSERT_EQ(file.cases.size(), 2u);
  EXPECT_STREQ(file.cases[0].kind->name, "steady");
  EXPECT_STREQ(file.cases[1].kind->name, "lyapunov");
  EXPECT_EQ(file.pinned["model_version"], "m1");
  // The case's tolerances over the file's; pin keeps the case's own apart.
  EXPECT_EQ(file.cases[0].tolerances,
            Json::parse(R"({"x_max_m": 1e-12, "x_min_m": "exact"})"));
  EXPECT_EQ(file.cases[0].own_tolerances, Json::parse(R"({"x_min_m": "exact"})"));
}

TEST(ReferenceFile, ARequestAloneIsACaseOnlyForPin) {
  const std::string requests =
      R"({"cases": [{"name": "r", "kind": "continue", "params": {"load_ratio": 5}}]})";
  EXPECT_THROW(LoadText(requests), UsageError);
  const ReferenceFile file = LoadText(requests, "requests.json", /*requests_allowed=*/true);
  ASSERT_EQ(file.cases.size(), 1u);
  EXPECT_TRUE(file.cases[0].expected.is_null() || file.cases[0].expected.empty());
}

// The message of the UsageError that loading `text` throws, or "" when it loads.
std::string LoadError(const std::string& text) {
  try {
    static_cast<void>(LoadText(text));
  } catch (const UsageError& error) {
    return error.what();
  }
  return "";
}

TEST(ReferenceFile, MalformedFilesAreRejectedNamingTheProblem) {
  EXPECT_NE(LoadError(R"({"cases": []})").find("holds no case"), std::string::npos);
  EXPECT_NE(LoadError(R"({"status": "double_sided"})").find("no \"params\""), std::string::npos);
  EXPECT_NE(LoadError(R"({"cases": [{"kind": "nonsense", "params": {}, "expected": {"a": 1}}]})")
                .find("unknown kind 'nonsense'"),
            std::string::npos);
  EXPECT_NE(LoadError(R"({"cases": [{"kind": "continue", "params": {}, "expected": {"a": 1}}]})")
                .find("must be a list of points"),
            std::string::npos);
  EXPECT_NE(LoadError("{not json").find("neither JSON nor JSON Lines"), std::string::npos);
}

}  // namespace
}  // namespace gearrattle::cli
