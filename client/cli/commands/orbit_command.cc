// `gearrattle orbit`: a periodic orbit by shooting from --x0-m/--v0-m-s (PeriodicOrbit,
// cached), stable or not; printed like `steady`.
#include <cmath>
#include <iostream>
#include <memory>

#include "../dynamics_json.h"
#include "../errors.h"
#include "../exit_codes.h"
#include "../json_output.h"
#include "../model_flags.h"
#include "../output_stream.h"
#include "../pinned_request.h"
#include "../system_json.h"
#include "../system_request.h"
#include "../system_table.h"
#include "../server_calls.h"
#include "../text_table.h"
#include "command.h"
#include "gearrattle/v1/gearrattle.grpc.pb.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

struct OrbitCommandOptions {
  ModelInputs inputs;
  bool json = false;
  std::string system_file;
};

void PrintTable(const v1::SteadyStateResponse& response, std::ostream& out) {
  const v1::SteadyResult& r = response.result();
  TextTable table({"quantity", "value", "unit"});
  table.AddRow({"outcome", SteadyOutcomeName(r.outcome()), ""});
  table.AddRow({"Newton iterations", std::to_string(r.periods_to_converge()), ""});
  table.AddRow({"multiplicity (k)", std::to_string(r.multiplicity()), "periods"});
  table.AddRow({"stable", r.stable() ? "yes" : "no", ""});
  for (int i = 0; i < r.floquet_multipliers_size(); ++i) {
    const v1::FloquetMultiplier& mu = r.floquet_multipliers(i);
    table.AddRow({"mu_" + std::to_string(i + 1),
                  FormatForReading(mu.re(), 10) + (mu.im() < 0 ? " - " : " + ") +
                      FormatForReading(std::abs(mu.im()), 10) + "i",
                  ""});
  }
  if (r.has_strobe()) {
    table.AddRow({"strobe x (t = 0)", FormatForReading(r.strobe().x_m(), 17), "m"});
    table.AddRow({"strobe v (t = 0)", FormatForReading(r.strobe().v_m_s(), 17), "m/s"});
  }
  table.AddRow({"status", ImpactStatusName(r.metrics().status()), ""});
  table.AddRow({"x max", FormatForReading(r.metrics().x_max_m()), "m"});
  table.AddRow({"x min", FormatForReading(r.metrics().x_min_m()), "m"});
  table.AddRow({"cache hit", response.cache_hit() ? "yes" : "no", ""});
  table.Print(out);
  if (!r.message().empty()) out << "message: " << r.message() << '\n';
}

int RunOrbit(const OrbitCommandOptions& options, const GlobalOptions& global) {
  v1::PeriodicOrbitRequest request;
  if (!options.system_file.empty()) {
    *request.mutable_system() = SystemSpecFromCommandLine(options.system_file, options.inputs);
  } else {
    *request.mutable_model() = ToModelSpec(options.inputs);
  }
  *request.mutable_options() = options.inputs.ToShootingOptions();
  auto stub = v1::GearRattle::NewStub(OpenChannel(global));
  const v1::SteadyStateResponse response = CallPeriodicOrbit(*stub, global, request);
  if (request.has_system()) {
    if (options.json) {
      const Json params =
          PinnedParams(FetchDescribe(*stub, global, kParamsWithoutDefaults), request);
      std::cout << SystemOrbitPrinted(response, request.system(), params).dump() << '\n';
    } else {
      PrintSystemSteadyTable(response, std::cout);
    }
    RequireWritten(std::cout, "stdout");
    const v1::SystemSteadyResult& r = response.system_result();
    if (r.outcome() == v1::STEADY_OUTCOME_SOLVER_FAILURE ||
        r.outcome() == v1::STEADY_OUTCOME_CANCELLED) {
      std::cerr << "error: periodic orbit " << SteadyOutcomeName(r.outcome()) << ": " << r.message()
                << '\n';
      return kExitServer;
    }
    return kExitSuccess;
  }
  if (options.json) {
    const Json params = PinnedParams(FetchDescribe(*stub, global, kParamsWithoutDefaults), request);
    std::cout << OrbitResponseToJson(response, params).dump() << '\n';
  } else {
    PrintTable(response, std::cout);
  }
  RequireWritten(std::cout, "stdout");
  const v1::SteadyOutcome outcome = response.result().outcome();
  if (outcome == v1::STEADY_OUTCOME_SOLVER_FAILURE || outcome == v1::STEADY_OUTCOME_CANCELLED) {
    std::cerr << "error: shooting " << SteadyOutcomeName(outcome) << ": "
              << response.result().message() << '\n';
    return kExitServer;
  }
  return kExitSuccess;
}

}  // namespace

Command AddOrbitCommand(CLI::App* app, const GlobalOptions* global) {
  auto options = std::make_shared<OrbitCommandOptions>();
  CLI::App* command = app->add_subcommand(
      "orbit",
      "Periodic orbit by shooting (Newton on P^k(z) = z) from the guess --x0-m/--v0-m-s; "
      "finds unstable orbits too; cached");
  AddModelFlags(command, &options->inputs);
  AddShootingFlags(command, &options->inputs);
  command->add_option("--system", options->system_file,
                      "a coupled system as JSON (docs/systems.md), its initial_state the guess");
  command->add_flag("--json", options->json, "print one JSON object (the keys of steady --json)");
  return {command, [options, global] { return RunOrbit(*options, *global); }};
}

}  // namespace gearrattle::cli
