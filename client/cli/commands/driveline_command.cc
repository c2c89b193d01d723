// `gearrattle driveline --file F.json`: a driveline in physical terms (docs/drivelines.md)
// resolved by the server into a coupled system and solved to its steady state; a table
// per contact (meshes, clutch stages, bearings) with a total, one per body, the powers;
// or one JSON object. With --sweep PATH (--from/--to/--steps or --values): one Sweep call
// over that path of the driveline, a line per point in order (a row, or a JSON object).
#include <algorithm>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "../connection.h"
#include "../driveline_answer.h"
#include "../driveline_file.h"
#include "../driveline_sweep.h"
#include "../errors.h"
#include "../exit_codes.h"
#include "../json_output.h"
#include "../model_flags.h"
#include "../output_stream.h"
#include "../params_json.h"
#include "../server_calls.h"
#include "../text_table.h"
#include "command.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

struct DrivelineCommandOptions {
  ModelInputs inputs;  // the steady options
  std::string file;
  bool json = false;
  std::string sweep;  // a path in the driveline
  std::optional<double> from, to;
  unsigned steps = 11;
  std::vector<double> values;
  std::string continuation = "none";
};

std::string Cell(double value) { return FormatForReading(value, 4); }

void PrintContacts(const v1::DrivelineResult& d, std::ostream& out) {
  TextTable table({"contact", "kind", "impacts drive (1/s)", "impacts coast (1/s)", "v rms", "v max",
                   "impact power (W)", "rattle index (dB)", "contact drive", "contact coast"});
  for (const v1::DrivelineContactResult& c : d.contacts()) {
    table.AddRow({c.name(), c.kind(), Cell(c.impact_rate_drive_hz()), Cell(c.impact_rate_coast_hz()),
                  Cell(c.impact_velocity_rms()), Cell(c.impact_velocity_max()),
                  Cell(c.impact_energy_rate_w()), Cell(c.rattle_index()),
                  Cell(c.contact_fraction_drive()), Cell(c.contact_fraction_coast())});
  }
  double drive = 0.0, coast = 0.0;
  for (const v1::DrivelineContactResult& c : d.contacts()) {
    drive += c.impact_rate_drive_hz();
    coast += c.impact_rate_coast_hz();
  }
  table.AddRow({"total", "", Cell(drive), Cell(coast), "", "", Cell(d.impact_energy_rate_w()),
                Cell(d.rattle_index()), "", ""});
  table.Print(out);
  out << "(v: m/s for meshes and bearings, rad/s for clutch stages)\n\n";
}

void PrintBodies(const v1::DrivelineResult& d, std::ostream& out) {
  TextTable table({"body", "speed (rpm)", "relative min (rad)", "relative max (rad)",
                   "relative speed min / max (rad/s)", "relative speed rms (rad/s)", "order",
                   "speed amplitude (rad/s)", "bearing min/max (m)"});
  for (const v1::DrivelineBodyResult& b : d.bodies()) {
    // The order that moves the body's speed most.
    v1::DrivelineOrderLine top;
    for (const v1::DrivelineOrderLine& line : b.orders()) {
      if (line.speed_rad_s() > top.speed_rad_s()) top = line;
    }
    const std::string bearing = b.has_bearing() ? Cell(b.bearing_min_m()) + " / " + Cell(b.bearing_max_m()) : "";
    table.AddRow({b.name() + (b.prescribed() ? " (prescribed)" : ""), Cell(b.nominal_speed_rpm()),
                  b.prescribed() ? "" : Cell(b.relative_min_rad()), b.prescribed() ? "" : Cell(b.relative_max_rad()),
                  b.prescribed() ? "" : Cell(b.relative_speed_min_rad_s()) + " / " + Cell(b.relative_speed_max_rad_s()),
                  b.prescribed() ? "" : Cell(b.relative_speed_rms_rad_s()), Cell(top.engine_order()),
                  Cell(top.speed_rad_s()), bearing});
  }
  table.Print(out);
  out << '\n';
}

void PrintDrivelineTable(const v1::SteadyStateResponse& response, std::ostream& out) {
  const v1::SystemSteadyResult& r = response.system_result();
  const v1::DrivelineResult& d = response.driveline_result();
  TextTable summary({"quantity", "value", "unit"});
  summary.AddRow({"outcome", SteadyOutcomeName(r.outcome()), ""});
  if (r.converged()) {
    summary.AddRow({"multiplicity (k)", std::to_string(r.multiplicity()), "periods"});
    summary.AddRow({"stable", r.stable() ? "yes" : "no", ""});
  } else if (r.averaged_periods() > 0) {
    summary.AddRow({"metrics averaged over", std::to_string(r.averaged_periods()), "periods"});
  }
  summary.AddRow({"coordinates", std::to_string(response.resolved_system().coordinates_size()), ""});
  summary.AddRow({"contacts", std::to_string(response.resolved_system().clearances_size()), ""});
  summary.AddRow({"input power", Cell(d.input_power_w()), "W"});
  summary.AddRow({"dissipated power", Cell(d.dissipated_power_w()), "W"});
  summary.AddRow({"load power", Cell(d.load_power_w()), "W"});
  summary.AddRow({"prescribed body's mean torque", Cell(d.prescribed_mean_torque_nm()), "N m"});
  summary.AddRow({"cache hit", response.cache_hit() ? "yes" : "no", ""});
  summary.AddRow({"wall time", FormatForReading(r.wall_time_s(), 3), "s"});
  summary.Print(out);
  out << '\n';
  if (!response.has_driveline_result()) {
    out << "message: " << r.message() << '\n';
    return;
  }
  PrintContacts(d, out);
  PrintBodies(d, out);
  if (!r.message().empty()) out << "message: " << r.message() << '\n';
}

int RunDrivelineSweep(const DrivelineCommandOptions& options, const GlobalOptions& global,
                      const v1::DrivelineSpec& driveline) {
  v1::SweepRequest request;
  *request.mutable_driveline() = driveline;
  *request.mutable_options() = ToSteadyOptions(options.inputs);
  v1::SweepAxis* axis = request.mutable_inner();
  axis->set_system_parameter(options.sweep);
  if (!options.values.empty()) {
    axis->mutable_values()->Add(options.values.begin(), options.values.end());
  } else {
    if (!options.from || !options.to) throw UsageError("--sweep needs --from and --to, or --values");
    axis->mutable_range()->set_start(*options.from);
    axis->mutable_range()->set_stop(*options.to);
    axis->mutable_range()->set_steps(options.steps);
  }
  request.set_continuation(ParseContinuation(options.continuation));
  return RunDrivelineSweepRequest(request, options.json, global);
}

int RunDriveline(const DrivelineCommandOptions& options, const GlobalOptions& global) {
  v1::SteadyStateRequest request;
  *request.mutable_driveline() = DrivelineSpecFromFile(options.file, "--file");
  if (!options.sweep.empty()) return RunDrivelineSweep(options, global, request.driveline());
  *request.mutable_options() = ToSteadyOptions(options.inputs);
  auto stub = v1::GearRattle::NewStub(OpenChannel(global));
  const v1::SteadyStateResponse response =
      CallSteadyStateRequest(*stub, global, request);
  const v1::SystemSteadyResult& r = response.system_result();
  if (options.json) {
    std::cout << DrivelineAnswerJson(response, RequestParamsJson(request)).dump() << '\n';
  } else {
    PrintDrivelineTable(response, std::cout);
  }
  RequireWritten(std::cout, "stdout");
  if (r.outcome() == v1::STEADY_OUTCOME_SOLVER_FAILURE || r.outcome() == v1::STEADY_OUTCOME_CANCELLED) {
    std::cerr << "error: steady state " << SteadyOutcomeName(r.outcome()) << ": " << r.message() << '\n';
    return kExitServer;
  }
  return kExitSuccess;
}

}  // namespace

Command AddDrivelineCommand(CLI::App* app, const GlobalOptions* global) {
  auto options = std::make_shared<DrivelineCommandOptions>();
  CLI::App* command = app->add_subcommand(
      "driveline", "A driveline in physical terms (docs/drivelines.md): steady state, stability "
                   "and the rattle of every mesh, clutch stage and bearing; cached");
  command->add_option("--file", options->file, "the driveline, as JSON (examples/drivelines/)")->required();
  AddSteadyFlags(command, &options->inputs);
  command->add_flag("--json", options->json, "print one JSON object (a line per point) instead of tables");
  command->add_option("--sweep", options->sweep,
                      "sweep this path of the driveline: speed_rpm, excitation_scale, "
                      "bodies[I].drag_torque_nm, couplings[I].drive_stages[J].stiffness_nm_per_rad, ...");
  command->add_option("--from", options->from, "the sweep's first value");
  command->add_option("--to", options->to, "the sweep's last value");
  command->add_option("--steps", options->steps, "the sweep's number of values (default 11)");
  command->add_option("--values", options->values, "the sweep's values, instead of a range")->delimiter(',');
  command->add_option("--continuation", options->continuation,
                      "none (default), forward or backward: each point from its neighbour's orbit");
  return {command, [options, global] { return RunDriveline(*options, *global); }};
}

}  // namespace gearrattle::cli
