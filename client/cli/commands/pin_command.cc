// `gearrattle pin`: run every case of a file and write it as a reference that `check`
// re-runs later. The input is anything `check` reads (a saved --json output, a
// reference to refresh) or a list of requests alone ({"cases": [{"name", "kind",
// "params"}]}); the output is the project's format with each case's request pinned (the
// server's defaults written in, pinned_request.h), its expected values from this run,
// the case's own tolerances kept, and the server's model, solver and SUNDIALS versions
// under "pinned". It is a command of its own rather than a flag of check, so that a CI
// job that checks can never rewrite its references by a stray flag, and so that its
// exit codes keep one meaning: 0 written, 2 usage, 3 server (nothing written), 5 output.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "../check/case_check.h"
#include "../check/pinned_versions.h"
#include "../check/reference_file.h"
#include "../check/reference_layout.h"
#include "../errors.h"
#include "../exit_codes.h"
#include "../output_stream.h"
#include "../server_calls.h"
#include "command.h"

#ifndef GEARRATTLE_VERSION
#define GEARRATTLE_VERSION "unknown"
#endif

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

struct PinCommandOptions {
  std::string input_path;
  std::string output_path;
};

// The expected values of a run: the printed object, or its rows, without what describes
// the run.
Json ExpectedOfRun(const ResultKind& kind, const Json& printed) {
  if (!kind.has_rows()) return ExpectedFromOutput(kind, printed);
  Json rows = Json::array();
  for (const Json& row : printed) rows.push_back(ExpectedFromOutput(kind, row));
  return rows;
}

// The pinned case, or nullopt (said on stderr) when the run gave nothing to pin.
std::optional<Json> PinCase(const ReferenceCase& reference, const v1::DescribeResponse& describe,
                            v1::GearRattle::Stub& stub, const GlobalOptions& global) {
  const ResultKind& kind = *reference.kind;
  const Request request = kind.with_defaults(describe, *ReadRequest(reference));
  const KindRun run = kind.run(*request, stub, global);
  Json expected = ExpectedOfRun(kind, run.printed);
  if (expected.empty()) {
    std::cerr << "error: case '" << reference.name << "': the run gave nothing to pin (a "
              << kind.name << " result without " << (kind.has_rows() ? kind.row_noun : "fields")
              << "s); nothing written\n";
    return std::nullopt;
  }
  Json pinned = Json::object();
  pinned["name"] = reference.name;
  pinned["kind"] = kind.name;
  pinned["params"] = kind.params_of(*request);
  pinned["expected"] = std::move(expected);
  if (!reference.own_tolerances.empty()) pinned["tolerances"] = reference.own_tolerances;
  return pinned;
}

// Written beside the output and renamed over it: a failed pin leaves the old file whole,
// and --output may be the input itself.
void WriteReference(const Json& document, const std::string& path) {
  const std::string temporary = path + ".pin-tmp";
  std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
  if (!file) throw OutputError("--output: cannot write '" + temporary + "'");
  file << ReferenceLayout(document);
  try {
    CloseWritten(file, "--output '" + temporary + "'");
  } catch (const OutputError&) {
    std::remove(temporary.c_str());
    throw;
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::remove(temporary.c_str());
    throw OutputError("--output: cannot rename '" + temporary + "' to '" + path +
                      "': " + error.message());
  }
}

int RunPin(const PinCommandOptions& options, const GlobalOptions& global) {
  const ReferenceFile input = LoadReferenceFile(options.input_path, /*requests_allowed=*/true);
  for (const ReferenceCase& reference : input.cases) static_cast<void>(ReadRequest(reference));

  auto stub = v1::GearRattle::NewStub(OpenChannel(global));
  const v1::DescribeResponse describe = CallDescribe(*stub, global);  // the versions are the point
  Json document = Json::object();
  Json pinned = VersionsJson(VersionsOf(describe));
  pinned["pinned_by"] = std::string("gearrattle ") + GEARRATTLE_VERSION;
  document["pinned"] = std::move(pinned);
  if (!input.tolerances.empty()) document["tolerances"] = input.tolerances;
  Json cases = Json::array();
  for (const ReferenceCase& reference : input.cases) {
    std::optional<Json> pinned_case = PinCase(reference, describe, *stub, global);
    if (!pinned_case) return kExitServer;
    cases.push_back(std::move(*pinned_case));
  }
  document["cases"] = std::move(cases);
  WriteReference(document, options.output_path);
  std::cout << "pin: " << input.cases.size() << " case(s) written to " << options.output_path
            << " (model " << describe.model_version() << ", solver " << describe.solver_version()
            << ")\n";
  return kExitSuccess;
}

}  // namespace

Command AddPinCommand(CLI::App* app, const GlobalOptions* global) {
  auto options = std::make_shared<PinCommandOptions>();
  CLI::App* command = app->add_subcommand(
      "pin", "Run every case of a file and write it as a reference for `check`, with the "
             "server's model and solver versions");
  command
      ->add_option("--reference", options->input_path,
                   "the cases to run: anything `check` reads, or {\"cases\": [{\"name\", "
                   "\"kind\", \"params\"}]} without expected values")
      ->required()
      ->type_name("FILE");
  command
      ->add_option("--output", options->output_path,
                   "the reference file to write (may be --reference itself)")
      ->required()
      ->type_name("FILE");
  return {command, [options, global] { return RunPin(*options, *global); }};
}

}  // namespace gearrattle::cli
