// `gearrattle gearbox --file FILE.json`: several loose gears on one excited shaft
// (Gearbox), one line per gear as the server finishes it, then the totals: a table, or
// JSON Lines (a gear's line carries the steady keys, its "name" and its full "params";
// the last line has "total": true).
//
// The file (docs/cli.md, examples/gearbox/):
//   {"common": {params every gear shares: the shaft, its harmonics, steady options},
//    "gears": [{"name": "1st", params of this gear}, ...]}
// with the params keys of `steady --json` ("params"); a gear's own keys win over the
// common ones. Steady options (max_periods, ...) hold for the whole call, so they go in
// "common" only.
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "../errors.h"
#include "../exit_codes.h"
#include "../input_schema.h"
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

Json ReadJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError("--file " + path + ": cannot be read");
  Json json = Json::parse(in, nullptr, false);
  if (json.is_discarded()) throw UsageError("--file " + path + ": not valid JSON");
  return json;
}

bool IsSteadyOption(const std::string& key) {
  const InputField* field = InputSchema::Get().Find(key, nullptr);
  return field != nullptr && field->root == InputRoot::kSteady;
}

v1::GearboxRequest ParseGearboxFile(const Json& file, const std::string& path) {
  if (!file.is_object()) throw UsageError(path + ": must be a JSON object");
  for (const auto& [key, value] : file.items()) {
    if (key != "common" && key != "gears") {
      throw UsageError(path + ": unknown key '" + key + "' (known: common, gears)");
    }
  }
  const Json common = file.value("common", Json::object());
  if (!common.is_object()) throw UsageError(path + ": \"common\" must be an object of params");
  if (!file.contains("gears") || !file["gears"].is_array() || file["gears"].empty()) {
    throw UsageError(path + ": \"gears\" must be a non-empty list of gears");
  }
  v1::GearboxRequest out;
  const ModelInputs shared = ModelInputsFromJson(common, path + ": common");
  *out.mutable_options() = ToSteadyOptions(shared);
  const Json& gears = file["gears"];
  for (std::size_t i = 0; i < gears.size(); ++i) {
    const std::string where = path + ": gears[" + std::to_string(i) + "]";
    const Json& gear = gears[i];
    if (!gear.is_object()) throw UsageError(where + " must be an object");
    Json params = common;
    std::string name;
    for (const auto& [key, value] : gear.items()) {
      if (key == "name") {
        if (!value.is_string()) throw UsageError(where + ".name must be a string");
        name = value.get<std::string>();
        continue;
      }
      if (IsSteadyOption(key)) {
        throw UsageError(where + "." + key +
                         ": steady options hold for the whole gearbox; put them in \"common\"");
      }
      params[key] = value;  // the gear's own value wins
    }
    v1::GearboxGear* out_gear = out.add_gears();
    out_gear->set_name(name);
    *out_gear->mutable_model() = ToModelSpec(ModelInputsFromJson(params, where));
  }
  return out;
}

Json GearJson(const v1::GearResult& gear, const std::optional<v1::DescribeResponse>& defaults,
              const v1::GearboxRequest& request) {
  Json json = Json::object();
  json["index"] = gear.index();
  json["name"] = gear.name();
  json["valid"] = !gear.has_invalid();
  if (gear.has_invalid()) {
    Json violations = Json::array();
    for (const v1::FieldViolation& v : gear.invalid().violations()) violations.push_back(FlatJson(v));
    json["violations"] = std::move(violations);
  } else {
    AddFlatFields(gear.result(), &json);
    json["cache_key"] = gear.cache_key();
    json["cache_hit"] = gear.cache_hit();
    json["resolved"] = FlatJson(gear.model());
  }
  const auto index = static_cast<int>(gear.index());
  if (index < request.gears_size()) {
    json["params"] = FullParams(defaults, request.gears(index).model(), request.options());
  }
  return json;
}

Json TotalJson(const v1::GearboxTotal& total) {
  Json json = Json::object();
  json["total"] = true;
  AddFlatFields(total, &json);
  return json;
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
  const v1::GearboxRequest request = ParseGearboxFile(ReadJsonFile(options.file), options.file);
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
          std::cout << TotalJson(t).dump() << '\n';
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
