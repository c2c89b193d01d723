#include "src/limits.h"

#include <string>

#include "gearrattle/input_error.h"
#include "src/status.h"

namespace gearrattle::server {
namespace {

// `field` is the proto path of the request field that asked for too much (reported in
// the BadRequest details); `what` is the quantity over the limit, which may be derived
// from several fields.
[[noreturn]] void Exceeded(const std::string& field, const std::string& what,
                           const std::string& value, const std::string& limit) {
  throw ServiceError(ServiceError::Kind::kLimit,
                     what + " = " + value + " exceeds this server's limit of " + limit,
                     {field, what + " is " + value + "; must be at most " + limit});
}

}  // namespace

void CheckSimulationLimits(const core::Model& model, const core::SimulationOptions& options,
                           std::uint64_t expected_samples, const ServiceLimits& limits) {
  if (options.t_end_s > limits.max_simulated_time_s) {
    Exceeded("t_end_s", "t_end_s", core::FormatDouble(options.t_end_s),
             core::FormatDouble(limits.max_simulated_time_s) + " s");
  }
  const double periods = options.t_end_s / model.Period();
  if (!(periods <= limits.max_simulated_periods)) {
    Exceeded("t_end_s", "t_end_s",
             core::FormatDouble(options.t_end_s) + " (" + core::FormatDouble(periods) +
                 " forcing periods)",
             core::FormatDouble(limits.max_simulated_periods) + " forcing periods");
  }
  if (expected_samples > limits.max_samples_per_simulation) {
    Exceeded(options.sample_dt_s > 0.0 ? "sample_dt_s" : "sample_times_s",
             "samples (the sample_dt_s grid over [0, t_end_s], both ends, plus sample_times_s)",
             std::to_string(expected_samples),
             std::to_string(limits.max_samples_per_simulation) + " samples per simulation");
  }
  if (options.block_size > limits.max_chunk_samples) {
    Exceeded("chunk_samples", "chunk_samples", std::to_string(options.block_size),
             std::to_string(limits.max_chunk_samples));
  }
}

void CheckSteadyLimits(const core::SteadyStateOptions& options, const ServiceLimits& limits) {
  if (options.max_periods > limits.max_periods) {
    Exceeded("options.max_periods", "options.max_periods", std::to_string(options.max_periods),
             std::to_string(limits.max_periods));
  }
  if (options.samples_per_period > limits.max_samples_per_period) {
    Exceeded("options.samples_per_period", "options.samples_per_period",
             std::to_string(options.samples_per_period),
             std::to_string(limits.max_samples_per_period));
  }
  const std::int64_t orbit_samples =
      std::int64_t{options.max_multiplicity} * options.samples_per_period + 1;
  if (orbit_samples > limits.max_orbit_samples) {
    Exceeded("options.samples_per_period",
             "options.max_multiplicity * options.samples_per_period + 1",
             std::to_string(orbit_samples),
             std::to_string(limits.max_orbit_samples) + " samples per steady orbit");
  }
}

void CheckSweepLimits(const core::SweepSpec& spec, const ServiceLimits& limits) {
  const std::uint64_t points = core::CountGridPoints(spec);
  if (points <= limits.max_sweep_points) return;
  // The axis that asks for more points: the outer one when it alone is over the limit.
  const bool outer = spec.outer && spec.outer->size() > limits.max_sweep_points;
  const core::SweepAxis& axis = outer ? *spec.outer : spec.inner;
  const std::string path = std::string(outer ? "outer" : "inner") +
                           (axis.range ? ".range.steps" : ".values");
  Exceeded(path, "sweep grid points (inner points * outer points)", std::to_string(points),
           std::to_string(limits.max_sweep_points) + " points per sweep (max_sweep_points)");
}

}  // namespace gearrattle::server
