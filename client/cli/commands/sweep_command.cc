// `gearrattle sweep`: steady states over a 1-D or 2-D grid. The server streams points as
// they finish, in any order; they are printed in index order (a point that arrives early
// waits in a buffer for its turn), as a table or as JSON Lines.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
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
#include "../sharded_sweep.h"
#include "../text_table.h"
#include "command.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

// How long `sweep --shards` waits for the replicas to connect before it starts the
// shards anyway (those that find no replica fail, are retried and say why).
constexpr std::chrono::milliseconds kReplicaConnectTimeout{3'000};

// One axis as given on the command line: a list, or a linear range of `steps` points.
struct AxisFlags {
  std::string parameter;
  std::optional<std::vector<double>> values;
  std::optional<double> from;
  std::optional<double> to;
  std::optional<int> steps;
};

struct SweepCommandOptions {
  ModelInputs inputs;
  AxisFlags inner;
  AxisFlags outer;
  std::string continuation = "none";
  bool json = false;
  int shards = 1;
};

// The server's names are the proto's; the model flags' spellings are accepted too
// (mean-force -> mean_force_n) when the unit does not change.
std::string CanonicalSweepParameter(std::string name) {
  for (char& c : name) {
    if (c == '-') c = '_';
  }
  static const std::map<std::string, std::string> kAliases = {
      {"alpha", "load_ratio"},
      {"mean_force", "mean_force_n"},
      {"force_amplitude", "force_amplitude_n"},
      {"mesh_stiffness", "mesh_stiffness_n_per_m"},
      {"pinion_inertia", "pinion_inertia_kg_m2"},
      {"gear_inertia", "gear_inertia_kg_m2"},
  };
  const auto alias = kAliases.find(name);
  return alias == kAliases.end() ? name : alias->second;
}

std::vector<double> AxisValues(const AxisFlags& axis, const std::string& flag_prefix) {
  const bool range = axis.from || axis.to || axis.steps;
  if (axis.values && range) {
    throw UsageError("--" + flag_prefix + "values conflicts with --" + flag_prefix + "from/--" +
                     flag_prefix + "to/--" + flag_prefix + "steps; give a list or a range");
  }
  if (axis.values) return *axis.values;
  if (!(axis.from && axis.to && axis.steps)) {
    throw UsageError("give --" + flag_prefix + "values a,b,c or all of --" + flag_prefix +
                     "from A --" + flag_prefix + "to B --" + flag_prefix + "steps N");
  }
  if (*axis.steps < 1) {
    throw UsageError("--" + flag_prefix + "steps = " + std::to_string(*axis.steps) +
                     " is outside the allowed range [1, server limit] (number of points)");
  }
  std::vector<double> values;
  const int count = *axis.steps;
  for (int i = 0; i < count; ++i) {
    // The last point is `to` itself, not from + (count-1) * step with its rounding error.
    values.push_back(i + 1 == count && count > 1
                         ? *axis.to
                         : *axis.from + (*axis.to - *axis.from) * i / std::max(count - 1, 1));
  }
  return values;
}

v1::Continuation ParseContinuation(const std::string& name) {
  if (name == "none") return v1::CONTINUATION_NONE;
  if (name == "forward") return v1::CONTINUATION_FORWARD;
  if (name == "backward") return v1::CONTINUATION_BACKWARD;
  throw UsageError("--continuation = '" + name + "' is not one of: none, forward, backward");
}

// Sets a sweep parameter in a spec, to report each point's full inputs; false when the
// name is not one this client knows (the point's params then show the base model).
bool SetSweepParameter(const std::string& name, double value, v1::ModelSpec* spec) {
  using Setter = void (*)(double, v1::ModelSpec*);
  static const std::map<std::string, Setter> kSetters = {
      {"load_ratio", [](double v, v1::ModelSpec* m) { m->mutable_loading()->set_load_ratio(v); }},
      {"mean_force_n",
       [](double v, v1::ModelSpec* m) { m->mutable_loading()->set_mean_force_n(v); }},
      {"force_amplitude_n",
       [](double v, v1::ModelSpec* m) { m->mutable_loading()->set_force_amplitude_n(v); }},
      {"frequency_hz",
       [](double v, v1::ModelSpec* m) { m->mutable_loading()->set_frequency_hz(v); }},
      {"phase_rad", [](double v, v1::ModelSpec* m) { m->mutable_loading()->set_phase_rad(v); }},
      {"mesh_stiffness_n_per_m",
       [](double v, v1::ModelSpec* m) { m->mutable_gear_pair()->set_mesh_stiffness_n_per_m(v); }},
      {"damping_ratio",
       [](double v, v1::ModelSpec* m) { m->mutable_gear_pair()->set_damping_ratio(v); }},
      {"half_backlash_m",
       [](double v, v1::ModelSpec* m) { m->mutable_gear_pair()->set_half_backlash_m(v); }},
      {"module_mm", [](double v, v1::ModelSpec* m) { m->mutable_gear_pair()->set_module_mm(v); }},
      {"pressure_angle_deg",
       [](double v, v1::ModelSpec* m) { m->mutable_gear_pair()->set_pressure_angle_deg(v); }},
      {"pinion_inertia_kg_m2",
       [](double v, v1::ModelSpec* m) { m->mutable_gear_pair()->set_pinion_inertia_kg_m2(v); }},
      {"gear_inertia_kg_m2",
       [](double v, v1::ModelSpec* m) { m->mutable_gear_pair()->set_gear_inertia_kg_m2(v); }},
      {"pinion_teeth",
       [](double v, v1::ModelSpec* m) {
         m->mutable_gear_pair()->set_pinion_teeth(static_cast<int>(std::lround(v)));
       }},
      {"gear_teeth",
       [](double v, v1::ModelSpec* m) {
         m->mutable_gear_pair()->set_gear_teeth(static_cast<int>(std::lround(v)));
       }},
  };
  const auto setter = kSetters.find(name);
  if (setter == kSetters.end()) return false;
  setter->second(value, spec);
  return true;
}

class OrderedSweepPrinter {
 public:
  OrderedSweepPrinter(const v1::SweepRequest& request, bool json,
                      std::optional<v1::ModelSpec> defaults)
      : request_(request), json_(json), defaults_(std::move(defaults)) {}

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
    if (!point.valid()) {
      invalid_points_.push_back(point.index());
    } else if (point.outcome() == v1::STEADY_OUTCOME_SOLVER_FAILURE ||
               point.outcome() == v1::STEADY_OUTCOME_CANCELLED) {
      failed_points_.push_back(point.index());
    }
    if (json_) {
      std::cout << PointToJson(point).dump() << '\n';
    } else {
      PrintRow(point);
    }
    RequireWritten(std::cout, "stdout");  // throws OutputError: the rest would be lost too
  }

  Json PointToJson(const v1::SweepPoint& point) const {
    const bool two_d = !request_.outer().parameter().empty();
    Json json = Json::object();
    json["index"] = point.index();
    json["inner_index"] = point.inner_index();
    json["outer_index"] = point.outer_index();
    json["parameter"] = request_.inner().parameter();
    json[request_.inner().parameter()] = point.inner_value();
    json["value"] = point.inner_value();
    if (two_d) {
      json["outer_parameter"] = request_.outer().parameter();
      json[request_.outer().parameter()] = point.outer_value();
      json["outer_value"] = point.outer_value();
    }
    json["valid"] = point.valid();
    if (!point.valid()) json["error"] = point.error();
    AddOrbitFields(point.outcome(), point.periods_to_converge(), point.multiplicity(),
                   point.poincare_points(), point.metrics(), &json);
    json["cache_key"] = point.cache_key();
    json["cache_hit"] = point.cache_hit();

    // The point's own inputs, so that `check` can pin any line of a sweep.
    v1::ModelSpec spec = request_.model();
    SetSweepParameter(request_.inner().parameter(), point.inner_value(), &spec);
    if (two_d) SetSweepParameter(request_.outer().parameter(), point.outer_value(), &spec);
    if (request_.continuation() != v1::CONTINUATION_NONE) {
      // With continuation the start state came from a neighbour: only the orbit is pinned.
      json["continuation"] =
          request_.continuation() == v1::CONTINUATION_FORWARD ? "forward" : "backward";
    }
    json["params"] = FullParams(defaults_, spec, request_.options());
    return json;
  }

  // Fixed-width columns, so rows can be printed one by one as their turn comes.
  static std::string Cell(std::string text, std::size_t width) {
    if (text.size() < width) text.resize(width, ' ');
    return text + ' ';
  }

  void PrintRow(const v1::SweepPoint& point) {
    const bool two_d = !request_.outer().parameter().empty();
    if (next_index_ == 0) {
      std::cout << Cell("index", 6) << (two_d ? Cell("outer", 12) : "") << Cell("value", 12)
                << Cell("status", 22) << Cell("k", 3) << Cell("x_max_m", 13) << Cell("x_min_m", 13)
                << Cell("a_max_m_s2", 13) << Cell("a_min_m_s2", 13) << Cell("entries", 8)
                << "cache\n";
    }
    std::string row = Cell(std::to_string(point.index()), 6);
    if (two_d) row += Cell(FormatForReading(point.outer_value()), 12);
    row += Cell(FormatForReading(point.inner_value()), 12);
    if (!point.valid()) {
      std::cout << row << "invalid: " << point.error() << '\n';
      return;
    }
    const v1::OrbitMetrics& metrics = point.metrics();
    row +=
        Cell(point.outcome() == v1::STEADY_OUTCOME_CONVERGED ? ImpactStatusName(metrics.status())
                                                             : SteadyOutcomeName(point.outcome()),
             22);
    row += Cell(std::to_string(point.multiplicity()), 3);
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
  const std::optional<v1::ModelSpec> defaults_;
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

v1::SweepRequest BuildRequest(const SweepCommandOptions& options) {
  if (options.inner.parameter.empty()) {
    throw UsageError("--param is required (e.g. load_ratio; `gearrattle describe` lists them)");
  }
  v1::SweepRequest request;
  *request.mutable_model() = ToModelSpec(options.inputs);
  *request.mutable_options() = ToSteadyOptions(options.inputs);
  request.mutable_inner()->set_parameter(CanonicalSweepParameter(options.inner.parameter));
  for (double value : AxisValues(options.inner, "")) request.mutable_inner()->add_values(value);

  const bool outer_given =
      options.outer.values || options.outer.from || options.outer.to || options.outer.steps;
  if (!options.outer.parameter.empty()) {
    request.mutable_outer()->set_parameter(CanonicalSweepParameter(options.outer.parameter));
    for (double value : AxisValues(options.outer, "outer-")) {
      request.mutable_outer()->add_values(value);
    }
  } else if (outer_given) {
    throw UsageError("--outer-values/--outer-from/--outer-to/--outer-steps need --outer-param");
  }
  request.set_continuation(ParseContinuation(options.continuation));
  return request;
}

int RunSweep(const SweepCommandOptions& options, const GlobalOptions& global) {
  const v1::SweepRequest request = BuildRequest(options);
  const std::uint64_t total = static_cast<std::uint64_t>(request.inner().values_size()) *
                              static_cast<std::uint64_t>(request.outer().parameter().empty()
                                                             ? 1
                                                             : request.outer().values_size());

  const std::shared_ptr<grpc::Channel> channel = OpenChannel(global);
  if (options.shards > 1) {
    // Unreachable now is not final: the shards' calls fail, are retried, and say why.
    const std::size_t addresses = StaticAddressCount(GrpcTarget(global.server));
    WaitForReplicas(channel, std::min<std::size_t>(addresses, options.shards),
                    kReplicaConnectTimeout);
  }
  auto stub = v1::GearRattle::NewStub(channel);
  std::optional<v1::ModelSpec> defaults;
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
              << "); see their \"error\"\n";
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

void AddAxisFlags(CLI::App* command, AxisFlags* axis, const std::string& prefix,
                  const std::string& group) {
  command
      ->add_option("--" + prefix + "param", axis->parameter,
                   "parameter to vary, SI units as in the proto: load_ratio, mean_force_n, "
                   "frequency_hz, damping_ratio, half_backlash_m, ...")
      ->type_name("NAME")
      ->group(group);
  const std::string values_flag = "--" + prefix + "values";
  command
      ->add_option_function<std::string>(
          values_flag,
          [axis, values_flag](const std::string& text) {
            axis->values = ParseDoubleList(values_flag, text);
          },
          "the values, comma separated")
      ->type_name("A,B,...")
      ->group(group);
  const std::string from_flag = "--" + prefix + "from";
  command
      ->add_option_function<std::string>(
          from_flag,
          [axis, from_flag](const std::string& text) {
            axis->from = ParseFiniteDouble(from_flag, text);
          },
          "first value of a linear range")
      ->type_name("A")
      ->group(group);
  const std::string to_flag = "--" + prefix + "to";
  command
      ->add_option_function<std::string>(
          to_flag,
          [axis, to_flag](const std::string& text) { axis->to = ParseFiniteDouble(to_flag, text); },
          "last value of the range (included)")
      ->type_name("B")
      ->group(group);
  const std::string steps_flag = "--" + prefix + "steps";
  command
      ->add_option_function<std::string>(
          steps_flag,
          [axis, steps_flag](const std::string& text) { axis->steps = ParseInt(steps_flag, text); },
          "number of points of the range, both ends included")
      ->type_name("N")
      ->group(group);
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
  command->add_flag("--json", options->json,
                    "one JSON object per point and line (steady keys plus index and value)");
  return {command, [options, global] { return RunSweep(*options, *global); }};
}

}  // namespace gearrattle::cli
