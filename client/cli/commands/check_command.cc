// `gearrattle check`: re-run each reference case with SteadyState and compare the result
// field by field within stated tolerances (check/comparison.h). Made for CI: exit 4 on any
// mismatch or on a case that compared no field at all (every expected field skipped: a
// check that compares nothing must not pass), 3 when a case could not be run, 0 when
// everything agrees. A file with no case is rejected when read (exit 2).
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "../check/comparison.h"
#include "../check/reference_file.h"
#include "../errors.h"
#include "../exit_codes.h"
#include "../json_output.h"
#include "../params_json.h"
#include "../number_parsing.h"
#include "../rpc_errors.h"
#include "../server_calls.h"
#include "../text_table.h"
#include "command.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

struct CheckCommandOptions {
  std::string reference_path;
  double tolerance_scale = 1.0;
  bool only_failures = false;
};

const char* VerdictText(FieldComparison::Verdict verdict) {
  switch (verdict) {
    case FieldComparison::Verdict::kOk:
      return "ok";
    case FieldComparison::Verdict::kMismatch:
      return "MISMATCH";
    case FieldComparison::Verdict::kSkipped:
      return "skip";
  }
  return "?";
}

int RunCheck(const CheckCommandOptions& options, const GlobalOptions& global) {
  if (!(options.tolerance_scale > 0.0)) {
    throw UsageError("--tolerance-scale = " + FormatDouble(options.tolerance_scale) +
                     " is outside the allowed range (0, inf)");
  }
  const std::vector<ReferenceCase> cases = LoadReferenceFile(options.reference_path);
  // Every case's params are read before the first call: a typo fails fast, with exit 2.
  std::vector<ModelInputs> inputs;
  for (const ReferenceCase& reference : cases) {
    inputs.push_back(
        ModelInputsFromJson(reference.params, "case '" + reference.name + "': params"));
  }

  auto stub = v1::GearRattle::NewStub(OpenChannel(global));
  TextTable table({"case", "field", "expected", "got", "|diff|", "tolerance", "ok"});
  int mismatches = 0;
  int compared = 0;
  int skipped = 0;
  int failed_cases = 0;
  std::vector<std::string> empty_cases;  // run, but not one field compared
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const ReferenceCase& reference = cases[i];
    v1::SteadyStateResponse response;
    try {
      response = CallSteadyState(*stub, global, ToModelSpec(inputs[i]), ToSteadyOptions(inputs[i]));
    } catch (const RpcFailure& failure) {
      ++failed_cases;
      std::cerr << "error: case '" << reference.name << "': " << failure.what() << ": "
                << DescribeRpcStatus(failure.status()) << '\n';
      table.AddRow({reference.name, "(rpc)", "", StatusCodeName(failure.status().error_code()), "",
                    "", "FAILED"});
      continue;
    }
    const Json got = SteadyResponseToJson(response, Json::object());
    // Fallbacks only matter for a server that leaves the resolved model empty.
    const double b =
        response.model().half_backlash_m() > 0 ? response.model().half_backlash_m() : 50e-6;
    const double wn = response.model().natural_frequency_rad_s() > 0
                          ? response.model().natural_frequency_rad_s()
                          : 1.0;
    const ToleranceContext context{b, wn, options.tolerance_scale};
    int compared_in_case = 0;
    for (const FieldComparison& row :
         CompareFields(reference.expected, got, reference.tolerances, context)) {
      switch (row.verdict) {
        case FieldComparison::Verdict::kOk:
          ++compared;
          ++compared_in_case;
          break;
        case FieldComparison::Verdict::kMismatch:
          ++compared;
          ++compared_in_case;
          ++mismatches;
          break;
        case FieldComparison::Verdict::kSkipped:
          ++skipped;
          break;
      }
      if (options.only_failures && row.verdict != FieldComparison::Verdict::kMismatch) continue;
      table.AddRow({reference.name, row.field, row.expected, row.got, row.difference, row.tolerance,
                    VerdictText(row.verdict)});
    }
    if (compared_in_case == 0) empty_cases.push_back(reference.name);
  }
  if (!table.empty()) table.Print(std::cout);
  std::cout << "check: " << cases.size() << " case(s), " << compared << " field(s) compared, "
            << mismatches << " mismatch(es), " << skipped
            << " skipped (not returned by the server)";
  if (failed_cases > 0) std::cout << ", " << failed_cases << " case(s) not run";
  if (!empty_cases.empty()) std::cout << ", " << empty_cases.size() << " case(s) compared nothing";
  std::cout << '\n';
  for (const std::string& name : empty_cases) {
    std::cerr << "error: case '" << name
              << "': no field compared: every expected field is one the server does not "
                 "return (skip) or a _diagnostic; a check must compare something\n";
  }
  if (failed_cases > 0) return kExitServer;
  return mismatches > 0 || !empty_cases.empty() ? kExitMismatch : kExitSuccess;
}

}  // namespace

Command AddCheckCommand(CLI::App* app, const GlobalOptions* global) {
  auto options = std::make_shared<CheckCommandOptions>();
  CLI::App* command = app->add_subcommand(
      "check", "Re-run reference cases and compare within tolerances (exit 4 on mismatch)");
  command
      ->add_option("--reference", options->reference_path,
                   "JSON file: {\"cases\": [...]}, shared/reference/public.json, the output of "
                   "`steady --json` or the JSON Lines of `sweep --json`")
      ->required()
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
  return {command, [options, global] { return RunCheck(*options, *global); }};
}

}  // namespace gearrattle::cli
