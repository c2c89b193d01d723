// `gearrattle sweep`: steady states over a 1-D or 2-D grid. The server streams points as
// they finish, in any order; they are printed in index order (a point that arrives early
// waits in a buffer for its turn), as a table or as JSON Lines.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <stdexcept>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "../errors.h"
#include "../exit_codes.h"
#include "../json_output.h"
#include "../model_flags.h"
#include "../number_parsing.h"
#include "../output_stream.h"
#include "../progress_bar.h"
#include "../server_calls.h"
#include "../input_schema.h"
#include "../params_json.h"
#include "../result_json.h"
#include "../sharded_sweep.h"
#include "../sweep_shards.h"
#include "../driveline_file.h"
#include "../driveline_sweep.h"
#include "../system_json.h"
#include "../system_request.h"
#include "../axis_flags.h"
#include "gearrattle/v1/options.pb.h"
#include "../text_table.h"
#include "command.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

// How long `sweep --shards` waits for the replicas to connect before it starts the
// shards anyway (those that find no replica fail, are retried and say why).
constexpr std::chrono::milliseconds kReplicaConnectTimeout{3'000};

struct SweepCommandOptions {
  ModelInputs inputs;
  AxisFlags inner;
  AxisFlags outer;
  std::string continuation = "none";
  bool json = false;
  int shards = 1;
  std::string system_file;
  std::string driveline_file;
};

class OrderedSweepPrinter {
 public:
  OrderedSweepPrinter(const v1::SweepRequest& request, bool json,
                      std::optional<v1::DescribeResponse> defaults)
      : request_(request), json_(json), defaults_(std::move(defaults)),
        system_params_(request.has_system() ? RequestParamsJson(request) : Json()) {}

  // Buffers `point`, then prints every point whose turn has come.
  void Add(const v1::SweepPoint& point) {
    pending_.emplace(point.index(), point);
    for (auto next = pending_.find(next_index_); next != pending_.end();
         next = pending_.find(next_index_)) {
      Print(next->second);
      pending_.erase(next);
      ++next_index_;
    }
  }

  std::uint64_t printed() const { return next_index_; }
  // Indices of the points whose inputs the server rejected ("valid": false).
  const std::vector<std::uint64_t>& invalid_points() const { return invalid_points_; }
  // Indices of the valid points the server could not compute: solver_failure, cancelled.
  const std::vector<std::uint64_t>& failed_points() const { return failed_points_; }
  std::size_t still_pending() const { return pending_.size(); }

 private:
  void Print(const v1::SweepPoint& point) {
    const v1::SteadyOutcome outcome =
        point.has_system_result() ? point.system_result().outcome() : point.result().outcome();
    if (point.has_invalid()) {
      invalid_points_.push_back(point.index());
    } else if (outcome == v1::STEADY_OUTCOME_SOLVER_FAILURE ||
               outcome == v1::STEADY_OUTCOME_CANCELLED) {
      failed_points_.push_back(point.index());
    }
    if (json_ && request_.has_system()) {
      std::cout << SystemSweepPointToJson(
                       point, SystemAxisName(request_.inner()),
                       HasOuterAxis(request_) ? SystemAxisName(request_.outer()) : "",
                       system_params_)
                       .dump()
                << '\n';
    } else if (request_.has_system()) {
      PrintSystemRow(point);
    } else if (json_) {
      std::cout << PointToJson(point).dump() << '\n';
    } else {
      PrintRow(point);
    }
    RequireWritten(std::cout, "stdout");  // throws OutputError: the rest would be lost too
  }

  Json PointToJson(const v1::SweepPoint& point) const {
    const bool two_d = HasOuterAxis(request_);
    // The point's own inputs, so that `check` can pin any line of a sweep.
    v1::ModelSpec spec = request_.model();
    SetInputNumber(InputOf(request_.inner().parameter()), point.inner_value(), &spec);
    if (two_d) SetInputNumber(InputOf(request_.outer().parameter()), point.outer_value(), &spec);
    Json json = SweepPointToJson(point, ParameterName(request_.inner().parameter()),
                                 two_d ? ParameterName(request_.outer().parameter()) : "",
                                 FullParams(defaults_, spec, request_.options()));
    if (request_.continuation() != v1::CONTINUATION_NONE) {
      // With continuation the start state came from a neighbour: only the orbit is pinned.
      json["continuation"] =
          request_.continuation() == v1::CONTINUATION_FORWARD ? "forward" : "backward";
    }
    return json;
  }

  // Fixed-width columns, so rows can be printed one by one as their turn comes.
  static std::string Cell(std::string text, std::size_t width) {
    if (text.size() < width) text.resize(width, ' ');
    return text + ' ';
  }

  // A system's point: outcome, k, stability and each coordinate's |Q_1|.
  void PrintSystemRow(const v1::SweepPoint& point) {
    const bool two_d = HasOuterAxis(request_);
    if (next_index_ == 0) {
      std::cout << Cell("index", 6) << (two_d ? Cell("outer", 12) : "") << Cell("value", 12)
                << Cell("outcome", 15) << Cell("k", 3) << Cell("stable", 7);
      for (const std::string& name : request_.system().coordinates()) {
        std::cout << Cell(name + " |Q_1|", 13);
      }
      std::cout << "cache\n";
    }
    std::string row = Cell(std::to_string(point.index()), 6);
    if (two_d) row += Cell(FormatForReading(point.outer_value()), 12);
    row += Cell(FormatForReading(point.inner_value()), 12);
    if (point.has_invalid()) {
      std::string why;
      for (const v1::FieldViolation& v : point.invalid().violations()) {
        why += (why.empty() ? "" : "; ") + v.field() + " " + v.description();
      }
      std::cout << row << "invalid: " << why << '\n';
      return;
    }
    const v1::SystemSteadyResult& r = point.system_result();
    row += Cell(SteadyOutcomeName(r.outcome()), 15) + Cell(std::to_string(r.multiplicity()), 3) +
           Cell(r.stable() ? "yes" : "no", 7);
    for (const v1::SystemCoordinateResult& c : r.coordinates()) {
      row += Cell(FormatForReading(c.fourier_amplitudes_size() > 1 ? c.fourier_amplitudes(1) : 0.0), 13);
    }
    std::cout << row << (point.cache_hit() ? "hit" : "miss") << '\n';
  }

  void PrintRow(const v1::SweepPoint& point) {
    const bool two_d = HasOuterAxis(request_);
    if (next_index_ == 0) {
      std::cout << Cell("index", 6) << (two_d ? Cell("outer", 12) : "") << Cell("value", 12)
                << Cell("status", 22) << Cell("k", 3) << Cell("x_max_m", 13) << Cell("x_min_m", 13)
                << Cell("a_max_m_s2", 13) << Cell("a_min_m_s2", 13) << Cell("entries", 8)
                << "cache\n";
    }
    std::string row = Cell(std::to_string(point.index()), 6);
    if (two_d) row += Cell(FormatForReading(point.outer_value()), 12);
    row += Cell(FormatForReading(point.inner_value()), 12);
    if (point.has_invalid()) {
      std::string why;
      for (const v1::FieldViolation& v : point.invalid().violations()) {
        why += (why.empty() ? "" : "; ") + v.field() + " " +
               (v.derived().empty() ? "" : v.derived() + " ") + v.description();
      }
      std::cout << row << "invalid: " << why << '\n';
      return;
    }
    const v1::SteadyResult& result = point.result();
    const v1::OrbitMetrics& metrics = result.metrics();
    row += Cell(result.converged() ? ImpactStatusName(metrics.status())
                                   : SteadyOutcomeName(result.outcome()),
                22);
    row += Cell(std::to_string(result.multiplicity()), 3);
    row += Cell(FormatForReading(metrics.x_max_m()), 13);
    row += Cell(FormatForReading(metrics.x_min_m()), 13);
    row += Cell(FormatForReading(metrics.a_max_m_s2()), 13);
    row += Cell(FormatForReading(metrics.a_min_m_s2()), 13);
    row += Cell(
        std::to_string(metrics.entries_driving()) + "/" + std::to_string(metrics.entries_driven()),
        8);
    std::cout << row << (point.cache_hit() ? "hit" : "miss") << '\n';
  }

  const v1::SweepRequest& request_;
  const bool json_;
  const std::optional<v1::DescribeResponse> defaults_;
  const Json system_params_;  // a system sweep's request, which each line carries
  std::map<std::uint64_t, v1::SweepPoint> pending_;
  std::uint64_t next_index_ = 0;
  std::vector<std::uint64_t> invalid_points_;
  std::vector<std::uint64_t> failed_points_;
};

// "3, 7, 12" or "3, 7, 12, ... (40 in all)": which points to look at.
std::string IndexList(const std::vector<std::uint64_t>& indices) {
  constexpr std::size_t kShown = 10;
  std::string text;
  for (std::size_t i = 0; i < indices.size() && i < kShown; ++i) {
    if (i > 0) text += ", ";
    text += std::to_string(indices[i]);
  }
  if (indices.size() > kShown) text += ", ... (" + std::to_string(indices.size()) + " in all)";
  return text;
}

// A driveline's axis: a path of the driveline (speed_rpm, bodies[I].drag_torque_nm, ...),
// its values' flags checked as any axis's.
void FillDrivelineAxis(const AxisFlags& axis, const std::string& flag_prefix, v1::SweepAxis* out) {
  AxisFlags values = axis;
  values.parameter = "frequency_hz";
  FillAxis(values, flag_prefix, out);
  out->clear_parameter();
  out->set_system_parameter(axis.parameter);
}

v1::SweepRequest BuildDrivelineRequest(const SweepCommandOptions& options) {
  if (!options.system_file.empty()) throw UsageError("--driveline conflicts with --system; give one");
  if (options.shards > 1) throw UsageError("--shards: a driveline's sweep is one call");
  v1::SweepRequest request;
  *request.mutable_driveline() = DrivelineSpecFromFile(options.driveline_file, "--driveline");
  *request.mutable_options() = ToSteadyOptions(options.inputs);
  FillDrivelineAxis(options.inner, "", request.mutable_inner());
  if (!options.outer.parameter.empty()) {
    FillDrivelineAxis(options.outer, "outer-", request.mutable_outer());
  } else if (options.outer.values || options.outer.from || options.outer.to || options.outer.steps) {
    throw UsageError("--outer-values/--outer-from/--outer-to/--outer-steps need --outer-param");
  }
  request.set_continuation(ParseContinuation(options.continuation));
  return request;
}

v1::SweepRequest BuildRequest(const SweepCommandOptions& options) {
  if (options.inner.parameter.empty()) {
    throw UsageError("--param is required (e.g. load_ratio; `gearrattle describe` lists them)");
  }
  if (!options.driveline_file.empty()) return BuildDrivelineRequest(options);
  v1::SweepRequest request;
  if (!options.system_file.empty()) {
    *request.mutable_system() = SystemSpecFromCommandLine(options.system_file, options.inputs);
  } else {
    *request.mutable_model() = ToModelSpec(options.inputs);
  }
  *request.mutable_options() = ToSteadyOptions(options.inputs);
  if (request.has_system()) {
    FillSystemAxis(options.inner, "", request.mutable_inner());
  } else {
    FillAxis(options.inner, "", request.mutable_inner());
  }
  const bool outer_given =
      options.outer.values || options.outer.from || options.outer.to || options.outer.steps;
  if (!options.outer.parameter.empty() && request.has_system()) {
    FillSystemAxis(options.outer, "outer-", request.mutable_outer());
  } else if (!options.outer.parameter.empty()) {
    FillAxis(options.outer, "outer-", request.mutable_outer());
  } else if (outer_given) {
    throw UsageError("--outer-values/--outer-from/--outer-to/--outer-steps need --outer-param");
  }
  request.set_continuation(ParseContinuation(options.continuation));
  return request;
}

int RunSweep(const SweepCommandOptions& options, const GlobalOptions& global) {
  const v1::SweepRequest request = BuildRequest(options);
  if (request.has_driveline()) return RunDrivelineSweepRequest(request, options.json, global);
  const std::uint64_t total = GridSize(request);

  const std::shared_ptr<grpc::Channel> channel = OpenChannel(global);
  if (options.shards > 1) {
    // Unreachable now is not final: the shards' calls fail, are retried, and say why.
    const std::size_t addresses = StaticAddressCount(GrpcTarget(global.server));
    WaitForReplicas(channel, std::min<std::size_t>(addresses, options.shards),
                    kReplicaConnectTimeout);
  }
  auto stub = v1::GearRattle::NewStub(channel);
  std::optional<v1::DescribeResponse> defaults;
  if (options.json) defaults = FetchServerDefaults(*stub, global);
  OrderedSweepPrinter printer(request, options.json, std::move(defaults));
  ProgressBar progress;

  std::uint64_t received = 0;
  const auto print = [&](const v1::SweepPoint& point) {
    ++received;
    progress.Finish();  // keep the bar off the lines printed to a terminal's stdout
    printer.Add(point);
    progress.Update(received, total);
  };
  grpc::Status status;
  if (options.shards > 1) {
    status = RunShardedSweep(*stub, global, request, options.shards, print);
  } else {
    grpc::ClientContext context;
    ApplyDeadline(global, std::nullopt, &context);
    auto reader = stub->Sweep(&context, request);
    v1::SweepPoint point;
    while (reader->Read(&point)) {
      try {
        print(point);
      } catch (const OutputError&) {
        // Nobody will see the remaining points: stop the server computing them.
        context.TryCancel();
        static_cast<void>(reader->Finish());
        throw;
      }
    }
    status = reader->Finish();
  }
  progress.Finish();
  if (!status.ok()) throw RpcFailure("Sweep on " + global.server, status);
  if (printer.still_pending() > 0 || printer.printed() != total) {
    std::cerr << "error: the sweep ended with " << printer.printed() << " of " << total
              << " points printed in order (" << printer.still_pending()
              << " received out of turn and never completed)\n";
    return kExitServer;
  }
  // As for `steady`: not converging is a result about the model, exit 0; a point the
  // server rejected or could not compute (solver_failure, cancelled) is a failure, exit 3,
  // reported once every point has been printed.
  int code = kExitSuccess;
  if (!printer.invalid_points().empty()) {
    std::cerr << "error: the server rejected the inputs of " << printer.invalid_points().size()
              << " point(s) (index " << IndexList(printer.invalid_points())
              << "); see their \"violations\"\n";
    code = kExitServer;
  }
  if (!printer.failed_points().empty()) {
    std::cerr << "error: the server could not compute " << printer.failed_points().size()
              << " point(s) (index " << IndexList(printer.failed_points())
              << "): outcome solver_failure or cancelled; see their \"outcome\"\n";
    code = kExitServer;
  }
  return code;
}

}  // namespace

Command AddSweepCommand(CLI::App* app, const GlobalOptions* global) {
  auto options = std::make_shared<SweepCommandOptions>();
  CLI::App* command = app->add_subcommand(
      "sweep", "Steady states over a 1-D or 2-D parameter grid, printed in index order");
  AddModelFlags(command, &options->inputs);
  AddSteadyFlags(command, &options->inputs);
  AddAxisFlags(command, &options->inner, "", "Sweep (inner axis, varies fastest)");
  AddAxisFlags(command, &options->outer, "outer-", "Sweep (optional outer axis)");
  command
      ->add_option("--continuation", options->continuation,
                   "none (default) | forward | backward: start each point from its "
                   "neighbour's steady state, to show hysteresis")
      ->type_name("MODE");
  command
      ->add_option("--shards", options->shards,
                   "split the sweep into N concurrent calls, spread over the replicas behind "
                   "--server by round_robin; a failed shard is retried elsewhere")
      ->type_name("N")
      ->check(CLI::Range(1, 1024));
  command->add_option("--system", options->system_file,
                      "a coupled system as JSON (docs/systems.md) instead of the gear pair: "
                      "--param and --outer-param frequency_hz, excitation_scale or a path "
                      "(clearances[I].upper, stiffness[I][J], initial_state.q[I], ...)");
  command->add_option("--driveline", options->driveline_file,
                      "a driveline as JSON (docs/drivelines.md): --param and --outer-param are "
                      "paths in it (speed_rpm, excitation_scale, bodies[I].drag_torque_nm, "
                      "couplings[I].drive_stages[J].stiffness_nm_per_rad, ...), printed as "
                      "`driveline --sweep` prints");
  command->add_flag("--json", options->json,
                    "one JSON object per point and line (steady keys plus index and value)");
  return {command, [options, global] { return RunSweep(*options, *global); }};
}

}  // namespace gearrattle::cli
