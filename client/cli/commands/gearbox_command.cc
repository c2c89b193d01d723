// `gearrattle gearbox --file FILE.json`: several loose gears on one excited shaft
// (Gearbox), one line per gear as the server finishes it, then the totals: a table, or
// JSON Lines (a gear's line carries the steady keys, its "name" and its full "params";
// the last line has "total": true).
//
// The file: gearbox_file.h (docs/cli.md, examples/gearbox/); the lines: gearbox_json.h.
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "../errors.h"
#include "../exit_codes.h"
#include "../gearbox_file.h"
#include "../json_file.h"
#include "../gearbox_json.h"
#include "../json_output.h"
#include "../message_json.h"
#include "../driveline_answer.h"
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
  // The coupled mode: the gears' pinions on one countershaft, driven by the prescribed
  // input shaft through the constant mesh, all solved as one driveline.
  bool coupled = false;
  double countershaft_inertia = 2.5e-3;  // kg m^2, its pinions included
  int input_teeth = 20, countershaft_teeth = 38;
  double constant_mesh_backlash = 40e-6;  // m
  std::optional<double> constant_mesh_stiffness;  // N/m; unset: the gears' common value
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

// One of a gear's full params (its own, the file's common ones, or the server's default).
double Number(const Json& params, const char* key, const std::string& gear) {
  if (!params.contains(key) || !params[key].is_number()) {
    throw UsageError("gear '" + gear + "': no number for '" + std::string(key) + "'");
  }
  return params[key].get<double>();
}

// The gearbox as one driveline (docs/drivelines.md, "The gearbox, coupled"): the input
// shaft prescribed so that the countershaft's nominal motion is the independent mode's
// shaft (speed and accelerations times z_cs / z_in, the firing order times z_in / z_cs:
// the same forcing frequency), the constant mesh to the countershaft, and each gear's
// mesh from the countershaft to its loose gear, with the gear's own geometry and drag.
v1::DrivelineSpec CoupledDriveline(const GearboxCommandOptions& options, const v1::GearboxRequest& request,
                                   const std::optional<v1::DescribeResponse>& defaults) {
  v1::DrivelineSpec d;
  v1::DrivelineBody* input = d.add_bodies();
  input->set_name("input shaft");
  v1::DrivelineBody* countershaft = d.add_bodies();
  countershaft->set_name("countershaft");
  countershaft->set_inertia_kg_m2(options.countershaft_inertia);
  const double ratio = static_cast<double>(options.countershaft_teeth) / options.input_teeth;
  Json shaft;  // the first gear's shaft: every gear must share it
  for (int i = 0; i < request.gears_size(); ++i) {
    const v1::GearboxGear& gear = request.gears(i);
    const Json p = FullParams(defaults, gear.model(), request.options());
    Json this_shaft = Json::object();
    for (const char* key : {"shaft_speed_rpm", "firing_order", "acceleration_harmonic", "excitation_scale",
                            "module_mm", "mesh_stiffness", "damping_ratio"}) {
      this_shaft[key] = p[key];
    }
    if (i == 0) shaft = this_shaft;
    if (this_shaft != shaft) {
      throw UsageError("--coupled: gear '" + gear.name() + "' has its own shaft speed, firing order, "
                       "harmonics, excitation scale, module, mesh stiffness or damping ratio; the "
                       "coupled mode needs them common (one countershaft, one constant mesh)");
    }
    v1::DrivelineBody* loose = d.add_bodies();
    loose->set_name(gear.name());
    loose->set_inertia_kg_m2(Number(p, "gear_inertia", gear.name()));
    loose->set_drag_torque_nm(Number(p, "drag_torque", gear.name()));
    loose->set_viscous_drag_nm_s(Number(p, "viscous_drag", gear.name()));
    v1::DrivelineMesh* mesh = d.add_meshes();
    mesh->set_name(gear.name());
    mesh->set_driver("countershaft");
    mesh->set_driven(gear.name());
    mesh->set_driver_teeth(static_cast<int>(Number(p, "pinion_teeth", gear.name())));
    mesh->set_driven_teeth(static_cast<int>(Number(p, "gear_teeth", gear.name())));
    mesh->set_module_mm(Number(p, "module_mm", gear.name()));
    mesh->set_pressure_angle_deg(Number(p, "pressure_angle_deg", gear.name()));
    mesh->set_half_backlash_m(Number(p, "half_backlash_m", gear.name()));
    mesh->set_mesh_stiffness_n_per_m(Number(p, "mesh_stiffness", gear.name()));
    mesh->set_damping_ratio(Number(p, "damping_ratio", gear.name()));
    mesh->set_linear_damping(p.value("damping", "nonlinear") == "linear");
  }
  if (request.gears_size() == 0) throw UsageError("--coupled: the file has no gears");
  v1::DrivelineMesh* constant = d.add_meshes();
  constant->set_name("constant mesh");
  constant->set_driver("input shaft");
  constant->set_driven("countershaft");
  constant->set_driver_teeth(options.input_teeth);
  constant->set_driven_teeth(options.countershaft_teeth);
  constant->set_module_mm(shaft["module_mm"].get<double>());
  constant->set_half_backlash_m(options.constant_mesh_backlash);
  constant->set_mesh_stiffness_n_per_m(options.constant_mesh_stiffness.value_or(shaft["mesh_stiffness"].get<double>()));
  constant->set_damping_ratio(shaft["damping_ratio"].get<double>());
  v1::DrivelineExcitation* e = d.mutable_excitation();
  e->set_body("input shaft");
  e->set_speed_rpm(shaft["shaft_speed_rpm"].get<double>() * ratio);
  e->set_firing_order(shaft["firing_order"].get<double>() / ratio);
  e->set_excitation_scale(shaft["excitation_scale"].get<double>());
  for (const Json& h : shaft["acceleration_harmonic"]) {
    v1::Harmonic* a = e->add_acceleration_harmonics();
    a->set_order(h["order"].get<int>());
    a->set_amplitude(h["amplitude"].get<double>() * ratio);
    a->set_phase_rad(h["phase_rad"].get<double>());
  }
  return d;
}

int RunCoupledGearbox(const GearboxCommandOptions& options, const GlobalOptions& global,
                      const v1::GearboxRequest& request) {
  auto stub = v1::GearRattle::NewStub(OpenChannel(global));
  v1::SteadyStateRequest steady;
  *steady.mutable_driveline() = CoupledDriveline(options, request, FetchServerDefaults(*stub, global));
  *steady.mutable_options() = request.options();
  const v1::SteadyStateResponse response = CallSteadyStateRequest(*stub, global, steady);
  const v1::SystemSteadyResult& r = response.system_result();
  const v1::DrivelineResult& d = response.driveline_result();
  if (options.json) {
    Json out = DrivelineAnswerJson(response);
    out["driveline_spec"] = MessageToJson(steady.driveline());
    std::cout << out.dump() << '\n';
  } else {
    TextTable table({"gear", "status", "impacts (1/s)", "v rms (m/s)", "impact power (W)",
                     "rattle index (dB)"});
    const std::string status = r.converged() ? "period " + std::to_string(r.multiplicity())
                               : r.averaged_periods() > 0 ? "averaged" : SteadyOutcomeName(r.outcome());
    for (const v1::DrivelineContactResult& c : d.contacts()) {
      table.AddRow({c.name(), status, FormatForReading(c.impact_rate_drive_hz() + c.impact_rate_coast_hz(), 5),
                    FormatForReading(c.impact_velocity_rms(), 4), FormatForReading(c.impact_energy_rate_w(), 4),
                    FormatForReading(c.rattle_index(), 4)});
    }
    double impacts = 0.0;
    for (const v1::DrivelineContactResult& c : d.contacts()) impacts += c.impact_rate_drive_hz() + c.impact_rate_coast_hz();
    table.AddRow({"total (coupled)", "", FormatForReading(impacts, 5), "",
                  FormatForReading(d.impact_energy_rate_w(), 4), FormatForReading(d.rattle_index(), 4)});
    table.Print(std::cout);
  }
  RequireWritten(std::cout, "stdout");
  if (r.outcome() == v1::STEADY_OUTCOME_SOLVER_FAILURE || r.outcome() == v1::STEADY_OUTCOME_CANCELLED) {
    std::cerr << "error: steady state " << SteadyOutcomeName(r.outcome()) << ": " << r.message() << '\n';
    return kExitServer;
  }
  return kExitSuccess;
}

int RunGearbox(const GearboxCommandOptions& options, const GlobalOptions& global) {
  const v1::GearboxRequest request =
      GearboxRequestFromJson(ReadJsonFile(options.file, "--file"), options.file);
  if (options.coupled) return RunCoupledGearbox(options, global, request);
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
                    "one JSON object per gear and line, then one with \"total\": true "
                    "(--coupled: one object, as driveline --json)");
  command->add_flag("--coupled", options->coupled,
                    "solve the gears as one driveline: their pinions on a countershaft driven by "
                    "the prescribed input shaft through the constant mesh (docs/drivelines.md)");
  command->add_option("--countershaft-inertia", options->countershaft_inertia,
                      "kg m^2, its pinions included (--coupled; default 2.5e-3)");
  command->add_option("--constant-mesh-teeth-input", options->input_teeth, "(--coupled; default 20)");
  command->add_option("--constant-mesh-teeth-countershaft", options->countershaft_teeth,
                      "(--coupled; default 38)");
  command->add_option("--constant-mesh-backlash", options->constant_mesh_backlash,
                      "half backlash, m (--coupled; default 40e-6)");
  command->add_option("--constant-mesh-stiffness", options->constant_mesh_stiffness,
                      "N/m (--coupled; default: the gears' mesh stiffness)");
  return {command, [options, global] { return RunGearbox(*options, *global); }};
}

}  // namespace gearrattle::cli
