// `gearrattle bifurcation`: a brute-force bifurcation diagram (Bifurcation), the
// parameter stepped up and/or down with the state carried along; one line per value as
// the server streams them: a table, or JSON Lines.
#include <iostream>
#include <memory>
#include <string>

#include "../axis_flags.h"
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
#include "command.h"
#include "gearrattle/v1/gearrattle.grpc.pb.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

struct BifurcationCommandOptions {
  ModelInputs inputs;
  AxisFlags axis;
  std::string direction = "up";
  bool json = false;
  std::string system_file;  // empty: the gear pair
  std::string driveline_file;
};

v1::DiagramDirection ParseDirection(const std::string& name) {
  if (name == "up") return v1::DIAGRAM_DIRECTION_UP;
  if (name == "down") return v1::DIAGRAM_DIRECTION_DOWN;
  if (name == "both") return v1::DIAGRAM_DIRECTION_BOTH;
  throw UsageError("--direction = '" + name + "' is not one of: up, down, both");
}

std::string Name(const google::protobuf::EnumDescriptor* type, int number) {
  return EnumValueName(type->FindValueByNumber(number));
}

std::string Cell(std::string text, std::size_t width) {
  if (text.size() < width) text.resize(width, ' ');
  return text + ' ';
}

void PrintRow(const v1::DiagramPoint& point, bool first) {
  if (first) {
    std::cout << Cell("index", 6) << Cell("dir", 5) << Cell("value", 14) << Cell("verdict", 15)
              << Cell("k", 3) << Cell("lambda_1 (1/s)", 15) << "strobe x (first of the last M, m)\n";
  }
  std::string row = Cell(std::to_string(point.index()), 6) +
                    Cell(Name(v1::DiagramDirection_descriptor(), point.direction()), 5) +
                    Cell(FormatForReading(point.value(), 10), 14);
  if (point.has_invalid()) {
    std::cout << row << "invalid: " << point.invalid().violations(0).field() << ' '
              << point.invalid().violations(0).description() << '\n';
    return;
  }
  const v1::AttractorResult& r = point.result();
  row += Cell(Name(v1::AttractorVerdict_descriptor(), r.verdict()), 15);
  row += Cell(std::to_string(r.multiplicity()), 3);
  row += Cell(r.exponents().empty() ? "-" : FormatForReading(r.exponents(0)), 15);
  // A system's: its first coordinate's strobe values.
  if (r.system_strobe_states_size() > 0) {
    row += FormatForReading(r.system_strobe_states(0).values(0));
  } else {
    row += r.strobe_x_m().empty() ? "-" : FormatForReading(r.strobe_x_m(0));
  }
  std::cout << row << '\n';
}

int RunBifurcation(const BifurcationCommandOptions& options, const GlobalOptions& global) {
  if (options.axis.parameter.empty()) {
    throw UsageError("--param is required (e.g. frequency_hz; `gearrattle describe` lists them)");
  }
  v1::BifurcationRequest request;
  const bool is_system = !options.system_file.empty() || !options.driveline_file.empty();
  if (!options.system_file.empty()) {
    *request.mutable_system() = SystemSpecFromCommandLine(options.system_file, options.inputs);
  } else if (!options.driveline_file.empty()) {
    *request.mutable_driveline() = DrivelineSpecFromFile(options.driveline_file, "--driveline");
  } else {
    *request.mutable_model() = ToModelSpec(options.inputs);
  }
  *request.mutable_options() = options.inputs.ToLyapunovOptions();
  if (is_system) {
    FillSystemAxis(options.axis, "", request.mutable_axis());
  } else {
    FillAxis(options.axis, "", request.mutable_axis());
  }
  request.set_direction(ParseDirection(options.direction));
  const std::string name = is_system && IsSystemParameterPath(options.axis.parameter)
                               ? options.axis.parameter
                               : ParameterName(request.axis().parameter());

  auto stub = v1::GearRattle::NewStub(OpenChannel(global));
  Json params;
  if (options.json) {
    params = PinnedParams(FetchDescribe(*stub, global, kParamsWithoutDefaults), request);
  }
  grpc::ClientContext context;
  ApplyDeadline(global, std::nullopt, &context);
  auto reader = stub->Bifurcation(&context, request);
  v1::DiagramPoint point;
  std::size_t printed = 0, invalid = 0, failed = 0;
  while (reader->Read(&point)) {
    if (point.has_invalid()) ++invalid;
    if (point.has_result() && point.result().outcome() != v1::RUN_OUTCOME_COMPLETED) ++failed;
    try {
      if (options.json && is_system) {
        std::cout << SystemDiagramPointToJson(point, name, params).dump() << '\n';
      } else if (options.json) {
        std::cout << DiagramPointToJson(point, name, params).dump() << '\n';
      } else {
        PrintRow(point, printed == 0);
      }
      RequireWritten(std::cout, "stdout");
    } catch (const OutputError&) {
      context.TryCancel();
      static_cast<void>(reader->Finish());
      throw;
    }
    ++printed;
  }
  const grpc::Status status = reader->Finish();
  if (!status.ok()) throw RpcFailure("Bifurcation on " + global.server, status);
  if (invalid > 0 || failed > 0) {
    std::cerr << "error: " << invalid << " value(s) rejected by the server, " << failed
              << " not computed (solver_failure); see their \"violations\" or \"outcome\"\n";
    return kExitServer;
  }
  return kExitSuccess;
}

}  // namespace

Command AddBifurcationCommand(CLI::App* app, const GlobalOptions* global) {
  auto options = std::make_shared<BifurcationCommandOptions>();
  CLI::App* command = app->add_subcommand(
      "bifurcation",
      "Bifurcation diagram: a parameter stepped up and/or down, the state carried along, the "
      "last strobe points and the largest Lyapunov exponent at each value");
  AddModelFlags(command, &options->inputs);
  AddLyapunovFlags(command, &options->inputs);
  AddAxisFlags(command, &options->axis, "", "Diagram axis");
  command->add_option("--driveline", options->driveline_file,
                      "a driveline as JSON (docs/drivelines.md), served as its resolved system");
  command->add_option("--system", options->system_file,
                      "a coupled system as JSON (docs/systems.md) instead of the gear pair; "
                      "--param frequency_hz, excitation_scale or a path (clearances[stop].upper, "
                      "stiffness[0][1])")
      ->type_name("FILE.json");
  command
      ->add_option("--direction", options->direction,
                   "up (default: the values in order) | down | both (up, then back down)")
      ->type_name("DIR");
  command->add_flag("--json", options->json,
                    "one JSON object per value and line (keys in docs/cli.md)");
  return {command, [options, global] { return RunBifurcation(*options, *global); }};
}

}  // namespace gearrattle::cli
