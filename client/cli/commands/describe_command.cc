// `gearrattle describe`: the server's versions, limits, defaults and sweep parameters.
#include <iostream>
#include <memory>

#include "../exit_codes.h"
#include "../json_output.h"
#include "../params_json.h"
#include "../output_stream.h"
#include "../server_calls.h"
#include "../text_table.h"
#include "command.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

std::string ScalarText(const Json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_float()) return FormatForReading(value.get<double>(), 12);
  return value.dump();
}

void PrintDescribeTable(const Json& description, std::ostream& out) {
  TextTable server({"server", "value"});
  for (const auto& [key, value] : description.items()) {
    if (value.is_primitive()) server.AddRow({key, ScalarText(value)});
  }
  server.Print(out);

  out << '\n';
  TextTable limits({"limit", "value"});
  for (const auto& [key, value] : description["limits"].items()) {
    limits.AddRow({key, ScalarText(value)});
  }
  limits.Print(out);

  out << '\n';
  TextTable steady({"steady-state default", "value"});
  for (const auto& [key, value] : description["steady_defaults"].items()) {
    steady.AddRow({key, ScalarText(value)});
  }
  steady.Print(out);

  out << '\n';
  TextTable defaults({"default input (params name)", "value"});
  for (const auto& [key, value] : description["defaults"].items()) {
    defaults.AddRow({key, ScalarText(value)});
  }
  defaults.Print(out);

  out << "\nsweep parameters:";
  for (const auto& name : description["sweep_parameters"]) out << ' ' << name.get<std::string>();
  out << '\n';
}

int RunDescribe(bool json, const GlobalOptions& global) {
  auto stub = v1::GearRattle::NewStub(OpenChannel(global));
  const v1::DescribeResponse response = CallDescribe(*stub, global);
  const Json description = DescribeResponseToJson(
      response, ParamsJsonFromSpec(response.defaults(), v1::SteadyOptions()));
  if (json) {
    std::cout << description.dump(2) << '\n';
  } else {
    PrintDescribeTable(description, std::cout);
  }
  RequireWritten(std::cout, "stdout");
  return kExitSuccess;
}

}  // namespace

Command AddDescribeCommand(CLI::App* app, const GlobalOptions* global) {
  auto json = std::make_shared<bool>(false);
  CLI::App* command =
      app->add_subcommand("describe", "Server versions, limits, model defaults, sweep parameters");
  command->add_flag("--json", *json, "print JSON instead of tables");
  return {command, [json, global] { return RunDescribe(*json, *global); }};
}

}  // namespace gearrattle::cli
