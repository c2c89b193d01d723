// `gearrattle check`: re-run each reference case through its kind (check/result_kind.h:
// steady states, sweep lines, orbits, branches, Lyapunov results, bifurcation diagrams)
// and compare the result field by field within stated tolerances. Made for CI: a table
// and a summary line with the counts on stdout, optionally a JUnit XML report, and exit
// 4 on any mismatch or on a case that compared no field at all (a check that compares
// nothing must not pass), 3 when a case could not be run, 0 when everything agrees. A
// file with no case, or a case whose params do not read, is rejected before anything is
// sent (exit 2). When the reference was pinned (gearrattle pin), the server's versions
// are compared with the pinned ones and any difference is warned about.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "../check/case_check.h"
#include "../check/junit_report.h"
#include "../check/pinned_versions.h"
#include "../check/reference_file.h"
#include "../check/tolerance_listing.h"
#include "../errors.h"
#include "../exit_codes.h"
#include "../number_parsing.h"
#include "../server_calls.h"
#include "../text_table.h"
#include "command.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

struct CheckCommandOptions {
  std::string reference_path;
  std::string junit_path;
  double tolerance_scale = 1.0;
  bool only_failures = false;
  bool list_tolerances = false;
};

const char* VerdictText(FieldComparison::Verdict verdict) {
  switch (verdict) {
    case FieldComparison::Verdict::kOk: return "ok";
    case FieldComparison::Verdict::kMismatch: return "MISMATCH";
    case FieldComparison::Verdict::kSkipped: return "skip";
    case FieldComparison::Verdict::kNotComparable: return "n/a";
  }
  return "?";
}

// The versions the server runs against those the reference was pinned with: warnings
// (on stderr and in the report) and the report's properties.
struct VersionNotes {
  std::vector<std::string> warnings;
  bool model_differs = false;
  std::vector<std::pair<std::string, std::string>> properties;
};

VersionNotes CompareWithPinned(const ReferenceFile& file,
                               const std::optional<v1::DescribeResponse>& describe,
                               const GlobalOptions& global) {
  VersionNotes notes;
  notes.properties.emplace_back("server", global.server);
  const ServerVersions pinned = VersionsFromJson(file.pinned);
  const Json pinned_json = VersionsJson(pinned);
  for (const auto& [key, value] : pinned_json.items()) {
    if (!value.get<std::string>().empty()) notes.properties.emplace_back("pinned_" + key, value);
  }
  if (!describe) return notes;
  const ServerVersions server = VersionsOf(*describe);
  const Json server_json = VersionsJson(server);
  for (const auto& [key, value] : server_json.items()) {
    notes.properties.emplace_back("server_" + key, value);
  }
  for (const VersionDifference& difference : CompareVersions(pinned, server)) {
    notes.warnings.push_back("warning: " + difference.text);
    notes.model_differs = notes.model_differs || difference.model;
  }
  return notes;
}

void PrintTable(const std::vector<CaseResult>& results, bool only_failures) {
  TextTable table({"case", "field", "expected", "got", "|diff|", "tolerance", "ok"});
  for (const CaseResult& result : results) {
    if (!result.error.empty()) {
      table.AddRow({result.name, "(rpc)", "", "not run", "", "", "FAILED"});
      continue;
    }
    for (const FieldComparison& row : result.fields) {
      if (only_failures && row.verdict != FieldComparison::Verdict::kMismatch) continue;
      table.AddRow({result.name, row.field, row.expected, row.got, row.difference, row.tolerance,
                    VerdictText(row.verdict)});
    }
  }
  if (!table.empty()) table.Print(std::cout);
}

// "check: 3 case(s): 2 passed, 1 failed, 0 errors; 40 field(s) compared, ..."
void PrintSummary(const std::vector<CaseResult>& results, const VersionNotes& notes) {
  int passed = 0, failed = 0, errors = 0, compared = 0, mismatches = 0, skipped = 0, empty = 0;
  for (const CaseResult& result : results) {
    passed += result.outcome() == CaseResult::Outcome::kPassed;
    failed += result.outcome() == CaseResult::Outcome::kFailed;
    errors += result.outcome() == CaseResult::Outcome::kError;
    empty += result.error.empty() && result.compared == 0;
    compared += result.compared;
    mismatches += result.mismatches;
    skipped += result.skipped;
  }
  std::cout << "check: " << results.size() << " case(s): " << passed << " passed, " << failed
            << " failed, " << errors << " error(s); " << compared << " field(s) compared, "
            << mismatches << " mismatch(es), " << skipped
            << " skipped (not returned by the server, or not comparable)";
  if (errors > 0) std::cout << "; " << errors << " case(s) not run";
  if (empty > 0) std::cout << "; " << empty << " case(s) compared nothing";
  if (notes.model_differs) std::cout << "; the server's model version differs from the pinned one";
  std::cout << '\n';
}

std::string SuiteName(const std::string& reference_path) {
  return std::filesystem::path(reference_path).stem().string();
}

int ExitCodeOf(const std::vector<CaseResult>& results) {
  int code = kExitSuccess;
  for (const CaseResult& result : results) {
    if (result.outcome() == CaseResult::Outcome::kError) return kExitServer;
    if (result.outcome() == CaseResult::Outcome::kFailed) code = kExitMismatch;
  }
  return code;
}

// The reference and every case's request, read before the first call. A file that
// cannot be used still gets a report (one errored case saying why), so that CI shows
// the reason where it shows results.
std::pair<ReferenceFile, std::vector<Request>> ReadReference(const CheckCommandOptions& options,
                                                             std::ofstream* junit) {
  try {
    ReferenceFile file = LoadReferenceFile(options.reference_path);
    std::vector<Request> requests;
    for (const ReferenceCase& reference : file.cases) requests.push_back(ReadRequest(reference));
    return {std::move(file), std::move(requests)};
  } catch (const UsageError& error) {
    if (junit->is_open()) {
      const CaseResult unusable{
          .name = "reference file", .kind = "reference", .error = error.what()};
      WriteJUnit(*junit, options.junit_path,
                 {SuiteName(options.reference_path), {unusable}, {}, {}});
    }
    throw;
  }
}

int RunCheck(const CheckCommandOptions& options, const GlobalOptions& global) {
  if (!(options.tolerance_scale > 0.0)) {
    throw UsageError("--tolerance-scale = " + FormatDouble(options.tolerance_scale) +
                     " is outside the allowed range (0, inf)");
  }
  if (options.list_tolerances) {
    PrintDefaultTolerances(std::cout);
    return kExitSuccess;
  }
  if (options.reference_path.empty()) throw UsageError("check needs --reference FILE");
  std::ofstream junit;
  if (!options.junit_path.empty()) junit = OpenJUnit(options.junit_path);
  const auto [file, requests] = ReadReference(options, &junit);

  auto stub = v1::GearRattle::NewStub(OpenChannel(global));
  const VersionNotes notes = CompareWithPinned(
      file,
      FetchDescribe(*stub, global, "the server's versions are not compared with the pinned ones"),
      global);
  for (const std::string& warning : notes.warnings) std::cerr << warning << '\n';
  std::vector<CaseResult> results;
  for (std::size_t i = 0; i < file.cases.size(); ++i) {
    for (CaseResult& result :
         CheckCase(file.cases[i], *requests[i], *stub, global, options.tolerance_scale)) {
      if (result.outcome() != CaseResult::Outcome::kPassed && result.mismatches == 0) {
        std::cerr << "error: case '" << result.name << "': " << result.Summary() << '\n';
      }
      results.push_back(std::move(result));
    }
  }
  PrintTable(results, options.only_failures);
  PrintSummary(results, notes);
  if (junit.is_open()) {
    WriteJUnit(junit, options.junit_path,
               {SuiteName(options.reference_path), results, notes.properties, notes.warnings});
  }
  return ExitCodeOf(results);
}

}  // namespace

Command AddCheckCommand(CLI::App* app, const GlobalOptions* global) {
  auto options = std::make_shared<CheckCommandOptions>();
  CLI::App* command = app->add_subcommand(
      "check", "Re-run reference cases and compare within tolerances (exit 4 on mismatch)");
  command
      ->add_option("--reference", options->reference_path,
                   "JSON file: {\"cases\": [...]} (as `gearrattle pin` writes it), "
                   "tests/data/public_reference.json, or the --json output of steady, sweep, "
                   "orbit, continue, lyapunov or bifurcation")
      ->type_name("FILE");
  command->add_option("--junit", options->junit_path,
                      "also write a JUnit XML report: one test case per reference case")
      ->type_name("FILE");
  command
      ->add_option_function<std::string>(
          "--tolerance-scale",
          [options](const std::string& text) {
            options->tolerance_scale = ParseFiniteDouble("--tolerance-scale", text);
          },
          "multiply every numeric tolerance by X (default 1)")
      ->type_name("X");
  command->add_flag("--only-failures", options->only_failures, "list only mismatching fields");
  command->add_flag("--list-tolerances", options->list_tolerances,
                    "print every kind's default tolerances with their reasons, and exit");
  return {command, [options, global] { return RunCheck(*options, *global); }};
}

}  // namespace gearrattle::cli
