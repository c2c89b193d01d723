// `gearrattle steady`: one SteadyState call; a readable summary or one JSON object.
#include <iostream>
#include <memory>

#include "../errors.h"
#include "../exit_codes.h"
#include "../json_output.h"
#include "../model_flags.h"
#include "../output_stream.h"
#include "../server_calls.h"
#include "../system_json.h"
#include "../system_table.h"
#include "../system_request.h"
#include "../text_table.h"
#include "command.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

struct SteadyCommandOptions {
  ModelInputs inputs;
  std::string system_file;
  bool json = false;
};

// Not converging is a result about the model; failing to compute is not.
int SteadyExitCode(v1::SteadyOutcome outcome, const std::string& message) {
  if (outcome == v1::STEADY_OUTCOME_SOLVER_FAILURE || outcome == v1::STEADY_OUTCOME_CANCELLED) {
    std::cerr << "error: steady state " << SteadyOutcomeName(outcome) << ": " << message << '\n';
    return kExitServer;
  }
  return kExitSuccess;
}

int RunSystemSteady(const SteadyCommandOptions& options, const GlobalOptions& global) {
  v1::SteadyStateRequest request;
  *request.mutable_system() = SystemSpecFromCommandLine(options.system_file, options.inputs);
  *request.mutable_options() = ToSteadyOptions(options.inputs);
  auto stub = v1::GearRattle::NewStub(OpenChannel(global));
  const v1::SteadyStateResponse response =
      CallSystemSteadyState(*stub, global, request.system(), request.options());
  if (options.json) {
    std::cout << SystemSteadyPrinted(response, request).dump() << '\n';
  } else {
    PrintSystemSteadyTable(response, std::cout);
  }
  RequireWritten(std::cout, "stdout");
  return SteadyExitCode(response.system_result().outcome(), response.system_result().message());
}

void PrintSteadyTable(const v1::SteadyStateResponse& response, std::ostream& out) {
  const v1::SteadyResult& result = response.result();
  const v1::OrbitMetrics& metrics = result.metrics();
  const v1::ResolvedModel& model = response.model();
  TextTable table({"quantity", "value", "unit"});
  table.AddRow({"status", ImpactStatusName(metrics.status()), ""});
  table.AddRow({"outcome", SteadyOutcomeName(result.outcome()), ""});
  table.AddRow({"periods to converge", std::to_string(result.periods_to_converge()), ""});
  table.AddRow({"multiplicity (k)", std::to_string(result.multiplicity()), "periods"});
  table.AddRow({"x max", FormatForReading(metrics.x_max_m()), "m"});
  table.AddRow({"x min", FormatForReading(metrics.x_min_m()), "m"});
  table.AddRow({"x rms", FormatForReading(metrics.x_rms_m()), "m"});
  table.AddRow({"a max", FormatForReading(metrics.a_max_m_s2()), "m/s^2"});
  table.AddRow({"a min", FormatForReading(metrics.a_min_m_s2()), "m/s^2"});
  table.AddRow({"a rms", FormatForReading(metrics.a_rms_m_s2()), "m/s^2"});
  table.AddRow({"entries driving side", std::to_string(metrics.entries_driving()), "per orbit"});
  table.AddRow({"entries driven side", std::to_string(metrics.entries_driven()), "per orbit"});
  table.AddRow({"time in driving contact", FormatForReading(metrics.fraction_driving_contact()),
                "fraction"});
  table.AddRow(
      {"time in free flight", FormatForReading(metrics.fraction_free_flight()), "fraction"});
  table.AddRow(
      {"time in driven contact", FormatForReading(metrics.fraction_driven_contact()), "fraction"});
  table.AddRow({"peak damping force", FormatForReading(metrics.peak_damping_force_n()), "N"});
  table.AddRow({"peak stiffness force", FormatForReading(metrics.peak_stiffness_force_n()), "N"});
  if (result.has_strobe()) {
    const v1::StrobePoint& strobe = result.strobe();
    table.AddRow({"strobe x (t = nT)", FormatForReading(strobe.x_m(), 17), "m"});
    table.AddRow({"strobe v (t = nT)", FormatForReading(strobe.v_m_s(), 17), "m/s"});
  }
  table.AddRow({"load ratio alpha", FormatForReading(model.load_ratio()), ""});
  table.AddRow({"linear threshold H(r)", FormatForReading(model.linear_amplification()), ""});
  table.AddRow({"period T", FormatForReading(model.period_s()), "s"});
  table.AddRow({"cache hit", response.cache_hit() ? "yes" : "no", ""});
  table.AddRow({"cache key", response.cache_key(), ""});
  table.AddRow({"wall time", FormatForReading(result.wall_time_s(), 3), "s"});
  table.Print(out);
  if (!result.message().empty()) out << "message: " << result.message() << '\n';
}

int RunSteady(const SteadyCommandOptions& options, const GlobalOptions& global) {
  if (!options.system_file.empty()) return RunSystemSteady(options, global);
  const v1::ModelSpec model = ToModelSpec(options.inputs);
  const v1::SteadyOptions steady_options = ToSteadyOptions(options.inputs);
  auto stub = v1::GearRattle::NewStub(OpenChannel(global));
  const v1::SteadyStateResponse response = CallSteadyState(*stub, global, model, steady_options);

  if (options.json) {
    const Json params = FullParams(FetchServerDefaults(*stub, global), model, steady_options);
    std::cout << SteadyResponseToJson(response, params).dump() << '\n';
  } else {
    PrintSteadyTable(response, std::cout);
  }
  RequireWritten(std::cout, "stdout");  // a lost result is exit 5, whatever the outcome
  return SteadyExitCode(response.result().outcome(), response.result().message());
}

}  // namespace

Command AddSteadyCommand(CLI::App* app, const GlobalOptions* global) {
  auto options = std::make_shared<SteadyCommandOptions>();
  CLI::App* command = app->add_subcommand(
      "steady", "Steady state (stroboscopic map until a period-k orbit repeats); cached");
  AddModelFlags(command, &options->inputs);
  AddSteadyFlags(command, &options->inputs);
  command->add_option("--system", options->system_file,
                      "a coupled system of N coordinates with clearances, as JSON "
                      "(docs/systems.md), instead of the gear pair");
  command->add_flag("--json", options->json,
                    "print one JSON object (keys in docs/cli.md) instead of a table");
  return {command, [options, global] { return RunSteady(*options, *global); }};
}

}  // namespace gearrattle::cli
