// The layout pin writes: the same JSON back, with one line per expected row so that a
// re-pinned reference diffs by row.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "cli/check/reference_layout.h"

namespace gearrattle::cli {
namespace {

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) lines.push_back(line);
  return lines;
}

const Json kDocument = Json::parse(R"({
  "pinned": {"model_version": "gearrattle-model-1", "solver_version": "gearrattle-solvers-1"},
  "tolerances": {"x_max_m": 1e-12},
  "cases": [
    {"name": "branch", "kind": "continue", "params": {"load_ratio": 5.0},
     "expected": [{"value": 2000.0, "event": null, "strobe_cycle_x_m": [5.6e-05]},
                  {"value": 2010.5, "event": "fold", "strobe_cycle_x_m": [5.7e-05]}]},
    {"name": "alpha", "params": {"load_ratio": 0.996}, "expected": {"status": "double_sided"},
     "tolerances": {"x_min_m": "exact"}}]})");

TEST(ReferenceLayout, ReadsBackAsTheSameDocumentKeysInOrder) {
  EXPECT_EQ(Json::parse(ReferenceLayout(kDocument)), kDocument);
  EXPECT_EQ(Json::parse(ReferenceLayout(kDocument)).dump(), kDocument.dump());
}

TEST(ReferenceLayout, EachRowOfABranchIsALineOfItsOwn) {
  const std::vector<std::string> lines = Lines(ReferenceLayout(kDocument));
  std::vector<std::string> rows;
  for (const std::string& line : lines) {
    if (line.find("\"value\":") != std::string::npos) rows.push_back(line);
  }
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0], R"(        {"value":2000.0,"event":null,"strobe_cycle_x_m":[5.6e-05]},)");
  EXPECT_EQ(rows[1], R"(        {"value":2010.5,"event":"fold","strobe_cycle_x_m":[5.7e-05]})");
  EXPECT_EQ(lines[1], R"(  "pinned": {"model_version":"gearrattle-model-1","solver_version":"gearrattle-solvers-1"},)");
}

}  // namespace
}  // namespace gearrattle::cli
