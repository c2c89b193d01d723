// `gearrattle continue`: a branch of periodic orbits followed in one parameter
// (Continue), printed point by point in branch order as the server streams them: a
// table, or one JSON object per line.
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "../axis_flags.h"
#include "../dynamics_json.h"
#include "../errors.h"
#include "../exit_codes.h"
#include "../json_output.h"
#include "../model_flags.h"
#include "../number_parsing.h"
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

struct ContinueCommandOptions {
  ModelInputs inputs;
  std::string parameter;
  std::optional<double> from;
  std::optional<double> to;
  std::optional<int> max_points;
  std::optional<double> initial_step;
  std::optional<double> max_step;
  std::optional<double> min_step;
  std::string system_file;
  std::string driveline_file;
  bool json = false;
};

v1::ContinueRequest BuildRequest(const ContinueCommandOptions& options) {
  if (options.parameter.empty() || !options.from || !options.to) {
    throw UsageError("give --param NAME --from A --to B (e.g. --param frequency_hz)");
  }
  v1::ContinueRequest request;
  if (!options.system_file.empty()) {
    *request.mutable_system() = SystemSpecFromCommandLine(options.system_file, options.inputs);
  } else if (!options.driveline_file.empty()) {
    *request.mutable_driveline() = DrivelineSpecFromFile(options.driveline_file, "--driveline");
  } else {
    *request.mutable_model() = ToModelSpec(options.inputs);
  }
  *request.mutable_options() = ToSteadyOptions(options.inputs);
  v1::ContinuationOptions* c = request.mutable_continuation();
  if ((request.has_system() || request.has_driveline()) && IsSystemParameterPath(options.parameter)) {
    c->set_system_parameter(options.parameter);
  } else {
    c->set_parameter(ParseSweepParameter(options.parameter, "--param"));
  }
  c->set_start(*options.from);
  c->set_stop(*options.to);
  if (options.max_points) c->set_max_points(*options.max_points);
  if (options.initial_step) c->set_initial_step(*options.initial_step);
  if (options.max_step) c->set_max_step(*options.max_step);
  if (options.min_step) c->set_min_step(*options.min_step);
  return request;
}

// Fixed-width columns, so that rows print as the points arrive.
std::string Cell(std::string text, std::size_t width) {
  if (text.size() < width) text.resize(width, ' ');
  return text + ' ';
}

std::string EventName(v1::BranchEvent event) {
  return event == v1::BRANCH_EVENT_NONE
             ? "-"
             : EnumValueName(v1::BranchEvent_descriptor()->FindValueByNumber(event));
}

// A system's point: the first coordinates' extrema instead of the gear pair's x.
void PrintSystemRow(const v1::BranchPoint& point, bool first) {
  const v1::SystemSteadyResult& orbit = point.system_orbit();
  if (first) {
    std::cout << Cell("index", 6) << Cell("value", 14) << Cell("event", 16) << Cell("k", 3)
              << Cell("stable", 7) << Cell("|mu_1|", 12);
    for (const v1::SystemCoordinateResult& c : orbit.coordinates()) {
      std::cout << Cell(c.name() + " |Q_1|", 13);
    }
    std::cout << '\n';
  }
  const double mu1 = orbit.floquet_log_moduli().empty() ? 0.0 : orbit.floquet_log_moduli(0);
  std::cout << Cell(std::to_string(point.index()), 6) << Cell(FormatForReading(point.value(), 10), 14)
            << Cell(EventName(point.event()), 16) << Cell(std::to_string(orbit.multiplicity()), 3)
            << Cell(orbit.stable() ? "yes" : "no", 7) << Cell(FormatForReading(std::exp(mu1)), 12);
  for (const v1::SystemCoordinateResult& c : orbit.coordinates()) {
    std::cout << Cell(FormatForReading(c.fourier_amplitudes_size() > 1 ? c.fourier_amplitudes(1) : 0.0), 13);
  }
  std::cout << '\n';
}

void PrintRow(const v1::BranchPoint& point, bool first) {
  if (point.has_system_orbit()) {
    PrintSystemRow(point, first);
    return;
  }
  if (first) {
    std::cout << Cell("index", 6) << Cell("value", 14) << Cell("event", 16) << Cell("k", 3)
              << Cell("stable", 7) << Cell("|mu_1|", 12) << Cell("status", 22)
              << Cell("x_max_m", 13) << "x_min_m\n";
  }
  const v1::SteadyResult& orbit = point.orbit();
  const double mu1 = orbit.floquet_log_moduli().empty() ? 0.0 : orbit.floquet_log_moduli(0);
  std::cout << Cell(std::to_string(point.index()), 6) << Cell(FormatForReading(point.value(), 10), 14)
            << Cell(EventName(point.event()), 16)
            << Cell(std::to_string(orbit.multiplicity()), 3) << Cell(orbit.stable() ? "yes" : "no", 7)
            << Cell(FormatForReading(std::exp(mu1)), 12)
            << Cell(ImpactStatusName(orbit.metrics().status()), 22)
            << Cell(FormatForReading(orbit.metrics().x_max_m()), 13)
            << FormatForReading(orbit.metrics().x_min_m()) << '\n';
}

int RunContinue(const ContinueCommandOptions& options, const GlobalOptions& global) {
  const v1::ContinueRequest request = BuildRequest(options);
  const std::string name = request.continuation().system_parameter().empty()
                               ? ParameterName(request.continuation().parameter())
                               : request.continuation().system_parameter();
  auto stub = v1::GearRattle::NewStub(OpenChannel(global));
  Json params;
  if (options.json) {
    params = PinnedParams(FetchDescribe(*stub, global, kParamsWithoutDefaults), request);
  }
  grpc::ClientContext context;
  ApplyDeadline(global, std::nullopt, &context);
  auto reader = stub->Continue(&context, request);
  v1::ContinueResponse message;
  std::optional<v1::BranchSummary> summary;
  bool first = true;
  while (reader->Read(&message)) {
    if (message.has_summary()) summary = message.summary();
    if (!message.has_point()) continue;
    const v1::BranchPoint& point = message.point();
    try {
      if (options.json && (request.has_system() || request.has_driveline())) {
        std::cout << SystemBranchPointToJson(point, name, params).dump() << '\n';
      } else if (options.json) {
        std::cout << BranchPointToJson(point, name, params).dump() << '\n';
      } else {
        PrintRow(point, first);
      }
      RequireWritten(std::cout, "stdout");
    } catch (const OutputError&) {
      context.TryCancel();  // nobody will see the rest of the branch
      static_cast<void>(reader->Finish());
      throw;
    }
    first = false;
  }
  const grpc::Status status = reader->Finish();
  if (!status.ok()) throw RpcFailure("Continue on " + global.server, status);
  if (!summary) {
    std::cerr << "error: the branch ended without a summary\n";
    return kExitServer;
  }
  const std::string end = EnumValueName(v1::BranchEnd_descriptor()->FindValueByNumber(summary->end()));
  std::cerr << "branch: " << summary->points() << " points, ended " << end
            << (summary->message().empty() ? "" : " (" + summary->message() + ")") << '\n';
  // A branch that ends inside the interval (a corrector that fails at the smallest step)
  // is a result about the model; one that never started or failed to compute is not.
  switch (summary->end()) {
    case v1::BRANCH_END_NO_STARTING_ORBIT:
      std::cerr << "error: no periodic orbit to start from at " << name << " = "
                << FormatForReading(request.continuation().start(), 10)
                << " (the steady state did not converge: try --x0-m/--v0-m-s, or "
                   "`gearrattle lyapunov` to see what the motion does)\n";
      return kExitServer;
    case v1::BRANCH_END_SOLVER_FAILURE:
    case v1::BRANCH_END_CANCELLED: return kExitServer;
    default: return kExitSuccess;
  }
}

template <typename T, typename Parse>
void AddNumberFlag(CLI::App* command, const std::string& flag, std::optional<T>* target,
                   Parse parse, const std::string& help, const std::string& type) {
  command
      ->add_option_function<std::string>(
          flag, [target, flag, parse](const std::string& text) { *target = parse(flag, text); }, help)
      ->type_name(type)
      ->group("Continuation");
}

}  // namespace

Command AddContinueCommand(CLI::App* app, const GlobalOptions* global) {
  auto options = std::make_shared<ContinueCommandOptions>();
  CLI::App* command = app->add_subcommand(
      "continue",
      "Follow a branch of periodic orbits (stable or not) in one parameter, from the steady "
      "state at --from, with its folds, period doublings and grazings");
  AddModelFlags(command, &options->inputs);
  AddSteadyFlags(command, &options->inputs);
  command->add_option("--param", options->parameter, "parameter to continue in (frequency_hz, ...)")
      ->type_name("NAME")
      ->group("Continuation");
  AddNumberFlag(command, "--from", &options->from, ParseFiniteDouble,
                "start: the steady state here begins the branch", "A");
  AddNumberFlag(command, "--to", &options->to, ParseFiniteDouble,
                "the branch ends when the parameter leaves [A, B]", "B");
  AddNumberFlag(command, "--max-points", &options->max_points, ParseInt,
                "stop after N branch points (events included)", "N");
  AddNumberFlag(command, "--initial-step", &options->initial_step, ParseFiniteDouble,
                "first arclength step (scaled: x / b, v / (b w_n), parameter / |B - A|)", "S");
  AddNumberFlag(command, "--max-step", &options->max_step, ParseFiniteDouble,
                "largest arclength step", "S");
  AddNumberFlag(command, "--min-step", &options->min_step, ParseFiniteDouble,
                "smallest arclength step before the branch ends", "S");
  command->add_option("--driveline", options->driveline_file,
                      "a driveline as JSON (docs/drivelines.md), served as its resolved system: "
                      "--param excitation_scale or a system path (its coordinates are the bodies)");
  command->add_option("--system", options->system_file,
                      "a coupled system as JSON (docs/systems.md) instead of the gear pair; "
                      "--param frequency_hz or excitation_scale");
  command->add_flag("--json", options->json,
                    "one JSON object per branch point and line (keys in docs/cli.md)");
  return {command, [options, global] { return RunContinue(*options, *global); }};
}

}  // namespace gearrattle::cli
