// `gearrattle gearbox --file FILE.json`: several loose gears on one excited shaft
// (Gearbox), one line per gear as the server finishes it, then the totals: a table, or
// JSON Lines (a gear's line carries the steady keys, its "name" and its full "params";
// the last line has "total": true).
//
// The file: gearbox_file.h (docs/cli.md, examples/gearbox/); the lines: gearbox_json.h.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "../errors.h"
#include "../exit_codes.h"
#include "../gearbox_file.h"
#include "../json_file.h"
#include "../gearbox_json.h"
#include "../json_output.h"
#include "../output_stream.h"
#include "../params_json.h"
#include "../result_json.h"
#include "../server_calls.h"
#include "../text_table.h"
#include "command.h"
#include "gearrattle/v1/gearrattle.grpc.pb.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

struct GearboxCommandOptions {
  std::string file;
  bool json = false;
};

// The gear's line, with its whole request as "params" (the server's defaults written in
// when Describe answered).
Json GearJson(const v1::GearResult& gear, const std::optional<v1::DescribeResponse>& defaults,
              const v1::GearboxRequest& request) {
  const auto index = static_cast<int>(gear.index());
  return GearLineJson(gear, index < request.gears_size()
                                ? FullParams(defaults, request.gears(index).model(),
                                             request.options())
                                : Json());
}

std::vector<std::string> GearRow(const v1::GearResult& gear) {
  if (gear.has_invalid()) {
    const v1::FieldViolation& v = gear.invalid().violations(0);
    return {gear.name(), "invalid: " + v.field() + " " + v.description(), "", "", "", "", ""};
  }
  const v1::SteadyResult& r = gear.result();
  const v1::OrbitMetrics& m = r.metrics();
  const std::string status =
      r.converged() ? ImpactStatusName(m.status()) : SteadyOutcomeName(r.outcome());
  return {gear.name(),
          status,
          FormatForReading(m.impact_rate_driving_hz() + m.impact_rate_driven_hz(), 5),
          FormatForReading(m.impact_velocity_rms_m_s(), 4),
          FormatForReading(m.impact_energy_rate_w(), 4),
          FormatForReading(m.input_power_w(), 4),
          FormatForReading(m.rattle_index(), 4)};
}

int RunGearbox(const GearboxCommandOptions& options, const GlobalOptions& global) {
  const v1::GearboxRequest request =
      GearboxRequestFromJson(ReadJsonFile(options.file, "--file"), options.file);
  auto stub = v1::GearRattle::NewStub(OpenChannel(global));
  std::optional<v1::DescribeResponse> defaults;
  if (options.json) defaults = FetchServerDefaults(*stub, global);

  grpc::ClientContext context;
  ApplyDeadline(global, std::nullopt, &context);
  auto reader = stub->Gearbox(&context, request);
  TextTable table({"gear", "status", "impacts (1/s)", "v rms (m/s)", "impact power (W)",
                   "input power (W)", "rattle index (dB)"});
  v1::GearboxResponse message;
  std::size_t invalid = 0, failed = 0;
  while (reader->Read(&message)) {
    try {
      if (message.has_gear()) {
        const v1::GearResult& gear = message.gear();
        if (gear.has_invalid()) ++invalid;
        if (gear.has_result() &&
            gear.result().outcome() != v1::STEADY_OUTCOME_CONVERGED &&
            gear.result().outcome() != v1::STEADY_OUTCOME_NOT_CONVERGED) {
          ++failed;
        }
        if (options.json) {
          std::cout << GearJson(gear, defaults, request).dump() << '\n';
        } else {
          table.AddRow(GearRow(gear));
        }
      } else if (message.has_total()) {
        const v1::GearboxTotal& t = message.total();
        if (options.json) {
          std::cout << GearboxTotalJson(t).dump() << '\n';
        } else {
          table.AddRow({"total (" + std::to_string(t.included()) + " of " +
                            std::to_string(t.gears()) + ", " + std::to_string(t.converged()) +
                            " periodic)",
                        "loudest: " + t.loudest_gear(), FormatForReading(t.impact_rate_hz(), 5), "",
                        FormatForReading(t.impact_energy_rate_w(), 4),
                        FormatForReading(t.input_power_w(), 4),
                        FormatForReading(t.rattle_index(), 4)});
        }
      }
      RequireWritten(std::cout, "stdout");
    } catch (const OutputError&) {
      context.TryCancel();
      static_cast<void>(reader->Finish());
      throw;
    }
  }
  const grpc::Status status = reader->Finish();
  if (!status.ok()) throw RpcFailure("Gearbox on " + global.server, status);
  if (!options.json) {
    table.Print(std::cout);
    RequireWritten(std::cout, "stdout");
  }
  if (invalid > 0 || failed > 0) {
    std::cerr << "error: " << invalid << " gear(s) rejected by the server, " << failed
              << " not computed; see their \"violations\" or \"outcome\"\n";
    return kExitServer;
  }
  return kExitSuccess;
}

}  // namespace

Command AddGearboxCommand(CLI::App* app, const GlobalOptions* global) {
  auto options = std::make_shared<GearboxCommandOptions>();
  CLI::App* command = app->add_subcommand(
      "gearbox",
      "Loose gears on one excited shaft (idle rattle of a manual transmission): each gear's "
      "steady state and rattle metrics, solved in parallel, then the totals");
  command->add_option("--file", options->file, "the gearbox, as JSON (docs/cli.md)")
      ->required()
      ->type_name("FILE");
  command->add_flag("--json", options->json,
                    "one JSON object per gear and line, then one with \"total\": true");
  return {command, [options, global] { return RunGearbox(*options, *global); }};
}

}  // namespace gearrattle::cli
