// `gearrattle lyapunov`: the Lyapunov exponents and verdict of the attractor a model
// settles on (Lyapunov, cached); a readable summary or one JSON object.
#include <iostream>
#include <memory>

#include "../dynamics_json.h"
#include "../errors.h"
#include "../exit_codes.h"
#include "../json_output.h"
#include "../model_flags.h"
#include "../output_stream.h"
#include "../pinned_request.h"
#include "../result_json.h"
#include "../server_calls.h"
#include "../system_json.h"
#include "../system_request.h"
#include "../text_table.h"
#include "../driveline_file.h"
#include "../message_json.h"
#include "command.h"
#include "gearrattle/v1/gearrattle.grpc.pb.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

struct LyapunovCommandOptions {
  ModelInputs inputs;
  std::string system_file;
  std::string driveline_file;
  bool json = false;
};

std::string VerdictName(v1::AttractorVerdict verdict) {
  return EnumValueName(v1::AttractorVerdict_descriptor()->FindValueByNumber(verdict));
}

void PrintTable(const v1::LyapunovResponse& response, std::ostream& out) {
  const v1::AttractorResult& r = response.result();
  TextTable table({"quantity", "value", "unit"});
  table.AddRow({"verdict", VerdictName(r.verdict()), ""});
  if (r.verdict() == v1::ATTRACTOR_VERDICT_PERIODIC) {
    table.AddRow({"multiplicity (k)", std::to_string(r.multiplicity()), "periods"});
  }
  for (int i = 0; i < r.exponents_size(); ++i) {
    const std::string name = "lambda_" + std::to_string(i + 1);
    table.AddRow({name, FormatForReading(r.exponents(i), 8), "1/s"});
    if (response.has_model()) {
      table.AddRow({name + " per period",
                    FormatForReading(r.exponents(i) * response.model().period_s(), 8), ""});
    }
    table.AddRow({name + " uncertainty", FormatForReading(r.exponent_uncertainty(i), 3), "1/s"});
  }
  if (response.has_model()) {
    table.AddRow({"contact fraction", FormatForReading(r.contact_fraction()), ""});
  }
  table.AddRow({"periods averaged", std::to_string(r.periods_averaged()), ""});
  table.AddRow({"cache hit", response.cache_hit() ? "yes" : "no", ""});
  table.AddRow({"cache key", response.cache_key(), ""});
  table.AddRow({"wall time", FormatForReading(r.wall_time_s(), 3), "s"});
  table.Print(out);
  if (!r.message().empty()) out << "message: " << r.message() << '\n';
}

int RunLyapunov(const LyapunovCommandOptions& options, const GlobalOptions& global) {
  v1::LyapunovRequest request;
  const bool system = !options.system_file.empty() || !options.driveline_file.empty();
  if (!options.system_file.empty()) {
    *request.mutable_system() = SystemSpecFromCommandLine(options.system_file, options.inputs);
  } else if (!options.driveline_file.empty()) {
    *request.mutable_driveline() = DrivelineSpecFromFile(options.driveline_file, "--driveline");
  } else {
    *request.mutable_model() = ToModelSpec(options.inputs);
  }
  *request.mutable_options() = options.inputs.ToLyapunovOptions();
  auto stub = v1::GearRattle::NewStub(OpenChannel(global));
  const v1::LyapunovResponse response = CallLyapunov(*stub, global, request);

  const v1::AttractorResult& result = response.result();
  if (options.json && request.has_driveline()) {
    // Served as its resolved system; the answer names the driveline it came from.
    const Json params = PinnedParams(FetchDescribe(*stub, global, kParamsWithoutDefaults), request);
    Json out = SystemLyapunovResponseToJson(response, v1::SystemSpec(), params);
    out.erase("system");
    out["driveline"] = MessageToJson(request.driveline());
    std::cout << out.dump() << '\n';
  } else if (options.json) {
    const Json params = PinnedParams(FetchDescribe(*stub, global, kParamsWithoutDefaults), request);
    std::cout << (system ? SystemLyapunovResponseToJson(response, request.system(), params)
                         : LyapunovResponseToJson(response, params))
                     .dump()
              << '\n';
  } else {
    PrintTable(response, std::cout);
  }
  RequireWritten(std::cout, "stdout");
  if (result.outcome() != v1::RUN_OUTCOME_COMPLETED) {
    std::cerr << "error: Lyapunov exponents " << RunOutcomeName(result.outcome()) << ": "
              << result.message() << '\n';
    return kExitServer;
  }
  return kExitSuccess;
}

}  // namespace

Command AddLyapunovCommand(CLI::App* app, const GlobalOptions* global) {
  auto options = std::make_shared<LyapunovCommandOptions>();
  CLI::App* command = app->add_subcommand(
      "lyapunov",
      "Lyapunov exponents of the attractor (exact tangent map) and a verdict: periodic, "
      "quasi_periodic, chaotic or not_settled; cached");
  AddModelFlags(command, &options->inputs);
  AddLyapunovFlags(command, &options->inputs);
  command->add_option("--driveline", options->driveline_file,
                      "a driveline as JSON (docs/drivelines.md), served as its resolved system");
  command->add_option("--system", options->system_file,
                      "a coupled system as JSON (docs/systems.md) instead of the gear pair: "
                      "all 2N exponents");
  command->add_flag("--json", options->json,
                    "print one JSON object (keys in docs/cli.md) instead of a table");
  return {command, [options, global] { return RunLyapunov(*options, *global); }};
}

}  // namespace gearrattle::cli
