// `gearrattle simulate`: a time history streamed from the server and written as it
// arrives, as CSV (default) or as JSON Lines (one object per message: header, chunks,
// summary). Contact events go to --events FILE as CSV. With --system FILE.json the run is
// of a coupled system: its coordinates, rates, accelerations and contact states.
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include "../csv_writer.h"
#include "../errors.h"
#include "../exit_codes.h"
#include "../json_output.h"
#include "../result_json.h"
#include "../model_flags.h"
#include "../number_parsing.h"
#include "../output_stream.h"
#include "../rpc_errors.h"
#include "../system_request.h"
#include "command.h"
#include "gearrattle/v1/gearrattle.grpc.pb.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

struct SimulateCommandOptions {
  ModelInputs inputs;
  std::optional<double> t_end_s;
  std::optional<double> sample_dt_s;
  std::optional<std::vector<double>> sample_times_s;
  std::optional<int> chunk_samples;
  std::string format = "csv";
  std::string output_path;  // empty: stdout
  std::string events_path;  // empty: no events file
  std::string system_file;  // empty: the gear pair
  std::optional<double> ramp_to_frequency_hz;
};

v1::SimulateRequest BuildRequest(const SimulateCommandOptions& options) {
  if (!options.t_end_s) throw UsageError("--t-end is required (end time of the run, s)");
  if (!(*options.t_end_s > 0.0)) {
    throw UsageError("--t-end = " + FormatDouble(*options.t_end_s) +
                     " is outside the allowed range (0, inf) s");
  }
  if (!options.sample_dt_s && !options.sample_times_s) {
    throw UsageError("give --sample-dt S (samples every S seconds) or --times t1,t2,...");
  }
  if (options.sample_dt_s && !(*options.sample_dt_s > 0.0)) {
    throw UsageError("--sample-dt = " + FormatDouble(*options.sample_dt_s) +
                     " is outside the allowed range (0, t-end] s");
  }
  if (options.format != "csv" && options.format != "json") {
    throw UsageError("--format = '" + options.format + "' is not one of: csv, json");
  }
  if (options.chunk_samples && *options.chunk_samples < 1) {
    throw UsageError("--chunk-samples = " + std::to_string(*options.chunk_samples) +
                     " is outside the allowed range [1, server limit]");
  }

  v1::SimulateRequest request;
  if (options.system_file.empty()) {
    *request.mutable_model() = ToModelSpec(options.inputs);
  } else {
    *request.mutable_system() = SystemSpecFromCommandLine(options.system_file, options.inputs);
  }
  request.set_t_end_s(*options.t_end_s);
  if (options.sample_dt_s) request.set_sample_dt_s(*options.sample_dt_s);
  if (options.sample_times_s) {
    double previous = 0.0;
    for (double t : *options.sample_times_s) {
      if (t < previous || t > *options.t_end_s) {
        throw UsageError("--times: " + FormatDouble(t) +
                         " breaks the rule: ascending, within [0, t-end = " +
                         FormatDouble(*options.t_end_s) + "] s");
      }
      previous = t;
      request.add_sample_times_s(t);
    }
  }
  if (options.chunk_samples)
    request.set_chunk_samples(static_cast<unsigned>(*options.chunk_samples));
  if (options.ramp_to_frequency_hz) request.set_ramp_to_frequency_hz(*options.ramp_to_frequency_hz);
  // Events cost the server little, but they are skipped unless someone will read them.
  request.set_omit_events(options.events_path.empty() && options.format != "json");
  return request;
}

Json HeaderToJson(const v1::SimulateHeader& header) {
  Json json = Json::object();
  json["type"] = "header";
  json["cache_key"] = header.cache_key();
  json["expected_samples"] = header.expected_samples();
  if (header.system_coordinates_size() > 0) {
    json["coordinates"] = header.system_coordinates();
    json["clearances"] = header.system_clearances();
  } else {
    json["resolved"] = FlatJson(header.model());
  }
  return json;
}

// Rows of `width` numbers from a flat column (sample-major).
Json Rows(const google::protobuf::RepeatedField<double>& column, int width) {
  Json rows = Json::array();
  for (int i = 0; width > 0 && i + width <= column.size(); i += width) {
    rows.push_back(std::vector<double>(column.begin() + i, column.begin() + i + width));
  }
  return rows;
}

Json SystemChunkToJson(const v1::SimulateChunk& chunk, const v1::SystemSpec& system) {
  const v1::SystemSampleColumns& samples = chunk.system_samples();
  const int n = system.coordinates_size();
  Json json = Json::object();
  json["type"] = "chunk";
  json["first_sample_index"] = chunk.first_sample_index();
  json["t"] = samples.t_s();
  json["q"] = Rows(samples.q(), n);
  json["v"] = Rows(samples.v(), n);
  json["a"] = Rows(samples.a(), n);
  Json contact = Json::array();
  const int e = system.clearances_size();
  for (int i = 0; e > 0 && i + e <= samples.contact_size(); i += e) {
    contact.push_back(std::vector<int>(samples.contact().begin() + i, samples.contact().begin() + i + e));
  }
  json["contact"] = std::move(contact);
  Json events = Json::array();
  for (const v1::SystemClearanceEvent& event : chunk.system_events()) {
    const bool known = event.clearance() >= 0 && event.clearance() < e;
    events.push_back({{"t", event.t_s()},
                      {"clearance", known ? system.clearances(event.clearance()).name()
                                          : std::to_string(event.clearance())},
                      {"stop", event.upper() ? "upper" : "lower"},
                      {"transition", event.enter() ? "enter" : "leave"},
                      {"gap_rate", event.gap_rate()}});
  }
  json["events"] = std::move(events);
  return json;
}

Json ChunkToJson(const v1::SimulateChunk& chunk) {
  const v1::SampleColumns& samples = chunk.samples();
  Json json = Json::object();
  json["type"] = "chunk";
  json["first_sample_index"] = chunk.first_sample_index();
  json["t_s"] = samples.t_s();
  json["x_m"] = samples.x_m();
  json["v_m_s"] = samples.v_m_s();
  json["a_m_s2"] = samples.a_m_s2();
  json["damping_force_n"] = samples.damping_force_n();
  json["stiffness_force_n"] = samples.stiffness_force_n();
  json["region"] = samples.region();
  Json events = Json::array();
  for (const v1::ContactEvent& event : chunk.events()) {
    events.push_back({{"t_s", event.t_s()},
                      {"side", ContactSideName(event.side())},
                      {"transition", event.enter() ? "enter" : "leave"},
                      {"v_m_s", event.v_m_s()}});
  }
  json["events"] = std::move(events);
  return json;
}

Json SummaryToJson(const v1::SimulateSummary& summary) {
  Json json = Json::object();
  json["type"] = "summary";
  json["outcome"] = RunOutcomeName(summary.outcome());
  json["message"] = summary.message();
  json["t_reached_s"] = summary.t_reached_s();
  if (summary.final_system_state_size() > 0) {
    json["final_state"] = summary.final_system_state();
  } else {
    json["final_x_m"] = summary.final_state().x_m();
    json["final_v_m_s"] = summary.final_state().v_m_s();
  }
  json["samples"] = summary.samples();
  json["events"] = summary.events();
  json["statistics"] = FlatJson(summary.statistics());
  json["wall_time_s"] = summary.wall_time_s();
  return json;
}

std::ofstream OpenForWriting(const std::string& path, const char* flag) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) throw UsageError(std::string(flag) + ": cannot write '" + path + "'");
  return file;
}

int RunSimulate(const SimulateCommandOptions& options, const GlobalOptions& global) {
  const v1::SimulateRequest request = BuildRequest(options);

  std::ofstream output_file;
  if (!options.output_path.empty()) output_file = OpenForWriting(options.output_path, "--output");
  std::ostream& out = options.output_path.empty() ? std::cout : output_file;
  const std::string out_name =
      options.output_path.empty() ? "stdout" : "--output '" + options.output_path + "'";
  const std::string events_name = "--events '" + options.events_path + "'";
  const bool is_system = request.has_system();
  const v1::SystemSpec& system = request.system();
  const std::vector<std::string> coordinates(system.coordinates().begin(), system.coordinates().end());
  std::vector<std::string> clearances;
  for (const v1::SystemClearance& c : system.clearances()) clearances.push_back(c.name());
  std::ofstream events_file;
  std::optional<EventCsvWriter> events;
  std::optional<SystemEventCsvWriter> system_events;
  if (!options.events_path.empty()) {
    events_file = OpenForWriting(options.events_path, "--events");
    if (is_system) {
      system_events.emplace(&events_file, clearances);
      system_events->WriteHeader();
    } else {
      events.emplace(&events_file);
      events->WriteHeader();
    }
  }
  const bool csv = options.format == "csv";
  SampleCsvWriter samples(&out);
  SystemSampleCsvWriter system_samples(&out, coordinates, clearances);
  if (csv && is_system) system_samples.WriteHeader(true, true, true, true);
  if (csv && !is_system) samples.WriteHeader();

  auto stub = v1::GearRattle::NewStub(OpenChannel(global));
  grpc::ClientContext context;
  ApplyDeadline(global, std::nullopt, &context);
  auto reader = stub->Simulate(&context, request);
  // Output that cannot be written ends the run: the server stops computing samples that
  // nobody will see, and the exit code says the output is incomplete.
  const auto require_written = [&](std::ostream& stream, const std::string& name) {
    try {
      RequireWritten(stream, name);
    } catch (const OutputError&) {
      context.TryCancel();
      static_cast<void>(reader->Finish());
      throw;
    }
  };

  v1::SimulateResponse message;
  std::optional<v1::SimulateSummary> summary;
  std::uint64_t samples_received = 0;
  while (reader->Read(&message)) {
    switch (message.payload_case()) {
      case v1::SimulateResponse::kHeader:
        if (!csv) out << HeaderToJson(message.header()).dump() << '\n';
        break;
      case v1::SimulateResponse::kChunk:
        samples_received += static_cast<std::uint64_t>(message.chunk().samples().t_s_size() +
                                                       message.chunk().system_samples().t_s_size());
        if (csv && is_system) {
          system_samples.WriteChunk(message.chunk().system_samples());
        } else if (csv) {
          samples.WriteChunk(message.chunk().samples());
        } else {
          out << (is_system ? SystemChunkToJson(message.chunk(), system) : ChunkToJson(message.chunk())).dump()
              << '\n';
        }
        // A reader at the other end of a pipe sees each chunk when it lands.
        require_written(out, out_name);
        if (events) events->WriteEvents(message.chunk().events());
        if (system_events) system_events->WriteEvents(message.chunk().system_events());
        if (events || system_events) require_written(events_file, events_name);
        break;
      case v1::SimulateResponse::kSummary:
        summary = message.summary();
        if (!csv) out << SummaryToJson(message.summary()).dump() << '\n';
        break;
      case v1::SimulateResponse::PAYLOAD_NOT_SET:
        break;
    }
  }
  const grpc::Status status = reader->Finish();
  // Lost output first: whatever the server said, the file or the pipe does not hold it.
  if (options.output_path.empty()) {
    RequireWritten(out, out_name);
  } else {
    CloseWritten(output_file, out_name);
  }
  if (events) CloseWritten(events_file, events_name);
  if (!status.ok()) throw RpcFailure("Simulate on " + global.server, status);
  if (!summary) {
    std::cerr << "error: the Simulate stream ended without a summary\n";
    return kExitServer;
  }
  std::cerr << "simulate: " << RunOutcomeName(summary->outcome()) << ", " << samples_received
            << " samples, " << summary->events() << " events, t reached "
            << FormatDouble(summary->t_reached_s()) << " s, wall " << summary->wall_time_s()
            << " s\n";
  if (summary->outcome() != v1::RUN_OUTCOME_COMPLETED) {
    std::cerr << "error: the run did not complete: " << summary->message() << '\n';
    return kExitServer;
  }
  return kExitSuccess;
}

}  // namespace

Command AddSimulateCommand(CLI::App* app, const GlobalOptions* global) {
  auto options = std::make_shared<SimulateCommandOptions>();
  CLI::App* command = app->add_subcommand(
      "simulate", "Time history over [0, t-end], streamed as CSV (units in the header) or JSON");
  AddModelFlags(command, &options->inputs);
  command->add_option("--system", options->system_file,
                      "a coupled system of N coordinates with clearances, as JSON "
                      "(docs/systems.md), instead of the gear pair")
      ->type_name("FILE.json");
  command
      ->add_option_function<std::string>(
          "--t-end",
          [options](const std::string& text) {
            options->t_end_s = ParseFiniteDouble("--t-end", text);
          },
          "end time (s) > 0 (required)")
      ->type_name("S");
  CLI::Option* sample_dt = command
                               ->add_option_function<std::string>(
                                   "--sample-dt",
                                   [options](const std::string& text) {
                                     options->sample_dt_s = ParseFiniteDouble("--sample-dt", text);
                                   },
                                   "a sample every S seconds from t = 0 (both ends included)")
                               ->type_name("S");
  command
      ->add_option_function<std::string>(
          "--times",
          [options](const std::string& text) {
            options->sample_times_s = ParseDoubleList("--times", text);
          },
          "samples at these times (s), ascending, comma separated; instead of --sample-dt")
      ->type_name("T1,T2,...")
      ->excludes(sample_dt);
  command->add_option("--format", options->format, "csv (default) | json (JSON Lines)")
      ->type_name("FORMAT");
  command->add_option("--output,-o", options->output_path, "write the samples to FILE, not stdout")
      ->type_name("FILE");
  command
      ->add_option("--events", options->events_path,
                   "write contact events to FILE as CSV: t_s,side,transition,v_m_s (a system's: "
                   "t,clearance,stop,transition,gap_rate)")
      ->type_name("FILE");
  command
      ->add_option_function<std::string>(
          "--chunk-samples",
          [options](const std::string& text) {
            options->chunk_samples = ParseInt("--chunk-samples", text);
          },
          "samples per streamed chunk (server default 4096)")
      ->type_name("N");
  command
      ->add_option_function<std::string>(
          "--ramp-to-frequency-hz",
          [options](const std::string& text) {
            options->ramp_to_frequency_hz = ParseFiniteDouble("--ramp-to-frequency-hz", text);
          },
          "a run-up: the forcing frequency ramped linearly from --frequency-hz to this over "
          "[0, t-end] (CVODE)")
      ->type_name("HZ");
  return {command, [options, global] { return RunSimulate(*options, *global); }};
}

}  // namespace gearrattle::cli
