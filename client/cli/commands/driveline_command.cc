// `gearrattle driveline --file F.json`: a driveline in physical terms (docs/drivelines.md)
// resolved by the server into a coupled system and solved to its steady state; a table
// per contact (meshes, clutch stages, bearings) with a total, one per body, the powers;
// or one JSON object.
#include <google/protobuf/util/json_util.h>

#include <iostream>
#include <memory>

#include "../errors.h"
#include "../exit_codes.h"
#include "../json_file.h"
#include "../json_output.h"
#include "../message_json.h"
#include "../model_flags.h"
#include "../output_stream.h"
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
                   "relative speed rms (rad/s)", "order", "speed amplitude (rad/s)", "bearing min/max (m)"});
  for (const v1::DrivelineBodyResult& b : d.bodies()) {
    // The order that moves the body's speed most.
    v1::DrivelineOrderLine top;
    for (const v1::DrivelineOrderLine& line : b.orders()) {
      if (line.speed_rad_s() > top.speed_rad_s()) top = line;
    }
    const std::string bearing = b.has_bearing() ? Cell(b.bearing_min_m()) + " / " + Cell(b.bearing_max_m()) : "";
    table.AddRow({b.name() + (b.prescribed() ? " (prescribed)" : ""), Cell(b.nominal_speed_rpm()),
                  b.prescribed() ? "" : Cell(b.relative_min_rad()), b.prescribed() ? "" : Cell(b.relative_max_rad()),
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

// Every field, zeros included, under its proto name.
Json Printed(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string text;
  if (!google::protobuf::util::MessageToJsonString(message, &text, options).ok()) {
    throw UsageError("cannot print the answer as JSON");
  }
  return Json::parse(text);
}

int RunDriveline(const DrivelineCommandOptions& options, const GlobalOptions& global) {
  v1::SteadyStateRequest request;
  MessageFromJson(ReadJsonFile(options.file, "--file"), request.mutable_driveline(), options.file);
  *request.mutable_options() = ToSteadyOptions(options.inputs);
  auto stub = v1::GearRattle::NewStub(OpenChannel(global));
  const v1::SteadyStateResponse response =
      CallSteadyStateRequest(*stub, global, request);
  const v1::SystemSteadyResult& r = response.system_result();
  if (options.json) {
    Json out = Json::object();
    out["outcome"] = SteadyOutcomeName(r.outcome());
    out["converged"] = r.converged();
    out["multiplicity"] = r.multiplicity();
    out["averaged_periods"] = r.averaged_periods();
    out["stable"] = r.stable();
    out["message"] = r.message();
    out["cache_key"] = response.cache_key();
    out["cache_hit"] = response.cache_hit();
    out["driveline"] = Printed(response.driveline_result());
    out["system_result"] = Printed(r);
    out["resolved_system"] = Printed(response.resolved_system());
    std::cout << out.dump() << '\n';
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
  command->add_flag("--json", options->json, "print one JSON object instead of tables");
  return {command, [options, global] { return RunDriveline(*options, *global); }};
}

}  // namespace gearrattle::cli
