// `gearrattle spectrum`: the spectrum of a model's steady motion (Spectrum): the gear
// coordinate's acceleration and the mesh force against frequency and order, exact lines
// for a periodic orbit, Welch's estimate for motion that never settles (docs/rattle.md,
// "Spectra"); a table of the lines or one JSON object.
#include <iostream>
#include <memory>
#include <optional>

#include "../errors.h"
#include "../exit_codes.h"
#include "../json_output.h"
#include "../model_flags.h"
#include "../number_parsing.h"
#include "../output_stream.h"
#include "../result_json.h"
#include "../rpc_errors.h"
#include "../text_table.h"
#include "command.h"
#include "gearrattle/v1/gearrattle.grpc.pb.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

struct SpectrumCommandOptions {
  ModelInputs inputs;
  std::optional<int> max_order, samples_per_period, periods, segment_periods;
  bool json = false;
};

Json ResponseToJson(const v1::SpectrumResponse& r) {
  Json json = Json::object();
  json["outcome"] = EnumValueName(v1::SteadyOutcome_descriptor()->FindValueByNumber(r.outcome()));
  json["message"] = r.message();
  json["multiplicity"] = r.multiplicity();
  json["basis"] = EnumValueName(v1::SpectrumBasis_descriptor()->FindValueByNumber(r.basis()));
  json["window"] = r.window();
  json["resolution_hz"] = r.resolution_hz();
  json["segments"] = r.segments();
  Json frequency = Json::array(), order = Json::array(), a = Json::array(), mesh = Json::array();
  for (const v1::SpectrumLine& line : r.lines()) {
    frequency.push_back(line.frequency_hz());
    order.push_back(line.order());
    a.push_back(line.acceleration_m_s2());
    mesh.push_back(line.mesh_force_n());
  }
  json["frequency_hz"] = std::move(frequency);
  json["order"] = std::move(order);
  json["acceleration_m_s2"] = std::move(a);
  json["mesh_force_n"] = std::move(mesh);
  json["wall_time_s"] = r.wall_time_s();
  json["resolved"] = FlatJson(r.model());
  return json;
}

void PrintTable(const v1::SpectrumResponse& r) {
  std::cout << "basis " << EnumValueName(v1::SpectrumBasis_descriptor()->FindValueByNumber(r.basis()))
            << ", window " << r.window() << ", resolution " << FormatForReading(r.resolution_hz())
            << " Hz" << (r.segments() > 0 ? ", " + std::to_string(r.segments()) + " segments" : "")
            << '\n';
  TextTable table({"order", "frequency (Hz)", "|a| (m/s^2)", "|F_mesh| (N)"});
  for (const v1::SpectrumLine& line : r.lines()) {
    table.AddRow({FormatForReading(line.order(), 6), FormatForReading(line.frequency_hz(), 8),
                  FormatForReading(line.acceleration_m_s2(), 6),
                  FormatForReading(line.mesh_force_n(), 6)});
  }
  table.Print(std::cout);
}

int RunSpectrum(const SpectrumCommandOptions& options, const GlobalOptions& global) {
  v1::SpectrumRequest request;
  *request.mutable_model() = ToModelSpec(options.inputs);
  *request.mutable_options() = ToSteadyOptions(options.inputs);
  v1::SpectrumOptions* s = request.mutable_spectrum();
  if (options.max_order) s->set_max_order(*options.max_order);
  if (options.samples_per_period) s->set_samples_per_period(*options.samples_per_period);
  if (options.periods) s->set_periods(*options.periods);
  if (options.segment_periods) s->set_segment_periods(*options.segment_periods);
  auto stub = v1::GearRattle::NewStub(OpenChannel(global));
  grpc::ClientContext context;
  ApplyDeadline(global, std::nullopt, &context);
  v1::SpectrumResponse response;
  const grpc::Status status = stub->Spectrum(&context, request, &response);
  if (!status.ok()) throw RpcFailure("Spectrum on " + global.server, status);
  if (options.json) {
    std::cout << ResponseToJson(response).dump() << '\n';
  } else {
    PrintTable(response);
  }
  RequireWritten(std::cout, "stdout");
  if (response.lines_size() == 0) {
    std::cerr << "error: no spectrum (" << response.message() << ")\n";
    return kExitServer;
  }
  return kExitSuccess;
}

}  // namespace

Command AddSpectrumCommand(CLI::App* app, const GlobalOptions* global) {
  auto options = std::make_shared<SpectrumCommandOptions>();
  CLI::App* command = app->add_subcommand(
      "spectrum",
      "Spectrum of the steady motion: |a| and |F_mesh| against frequency and order (exact "
      "lines of a periodic orbit, Welch's estimate where the motion never settles)");
  AddModelFlags(command, &options->inputs);
  const auto number = [&](const char* flag, std::optional<int>* target, const char* help) {
    command
        ->add_option_function<std::string>(
            flag, [target, flag](const std::string& text) { *target = ParseInt(flag, text); }, help)
        ->type_name("N")
        ->group("Spectrum");
  };
  number("--max-order", &options->max_order, "lines up to this order of the forcing frequency (32)");
  number("--spectrum-samples", &options->samples_per_period,
         "samples per forcing period of Welch's segments (256)");
  number("--spectrum-periods", &options->periods,
         "never settling: the periods analysed after the steady-state run (256)");
  number("--segment-periods", &options->segment_periods,
         "never settling: periods per segment (16): the resolution is f / this");
  command->add_flag("--json", options->json, "print one JSON object (keys in docs/cli.md)");
  return {command, [options, global] { return RunSpectrum(*options, *global); }};
}

}  // namespace gearrattle::cli
