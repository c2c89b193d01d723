#include "src/limits.h"

#include <algorithm>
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

void CheckBranchPoints(int max_points, const ServiceLimits& limits) {
  if (max_points > limits.max_branch_points) {
    Exceeded("continuation.max_points", "continuation.max_points", std::to_string(max_points),
             std::to_string(limits.max_branch_points) + " branch points");
  }
}

// The forcing periods of one Lyapunov computation (a gear pair's or a system's).
void CheckLyapunovPeriods(int transient_periods, int periods, const ServiceLimits& limits) {
  const std::int64_t total = std::int64_t{transient_periods} + periods;
  if (total > limits.max_lyapunov_periods) {
    Exceeded("options.periods", "options.transient_periods + options.periods",
             std::to_string(total), std::to_string(limits.max_lyapunov_periods) + " forcing periods");
  }
}

// A time history's length, samples and chunks (a gear pair's or a system's).
void CheckRunLimits(double period_s, double t_end_s, double sample_dt_s, std::size_t block_size,
                    std::uint64_t expected_samples, const ServiceLimits& limits) {
  if (t_end_s > limits.max_simulated_time_s) {
    Exceeded("t_end_s", "t_end_s", core::FormatDouble(t_end_s),
             core::FormatDouble(limits.max_simulated_time_s) + " s");
  }
  const double periods = t_end_s / period_s;
  if (!(periods <= limits.max_simulated_periods)) {
    Exceeded("t_end_s", "t_end_s",
             core::FormatDouble(t_end_s) + " (" + core::FormatDouble(periods) +
                 " forcing periods)",
             core::FormatDouble(limits.max_simulated_periods) + " forcing periods");
  }
  if (expected_samples > limits.max_samples_per_simulation) {
    Exceeded(sample_dt_s > 0.0 ? "sample_dt_s" : "sample_times_s",
             "samples (the sample_dt_s grid over [0, t_end_s], both ends, plus sample_times_s)",
             std::to_string(expected_samples),
             std::to_string(limits.max_samples_per_simulation) + " samples per simulation");
  }
  if (block_size > limits.max_chunk_samples) {
    Exceeded("chunk_samples", "chunk_samples", std::to_string(block_size),
             std::to_string(limits.max_chunk_samples));
  }
}

// A diagram's values and the forcing periods they cost (a gear pair's or a system's).
void CheckDiagramSize(std::uint64_t values, bool from_range, core::DiagramDirection direction,
                      int transient_periods, int periods_per_value, const ServiceLimits& limits) {
  const std::string path = from_range ? "axis.range.steps" : "axis.values";
  if (values > limits.max_diagram_values) {
    Exceeded(path, "axis values", std::to_string(values),
             std::to_string(limits.max_diagram_values) + " values per diagram");
  }
  const std::uint64_t passes = direction == core::DiagramDirection::kBoth ? 2 : 1;
  const std::uint64_t per_value =
      static_cast<std::uint64_t>(transient_periods) + static_cast<std::uint64_t>(periods_per_value);
  const std::uint64_t periods = values * passes * per_value;  // < 2^64: each factor is bounded
  if (periods > static_cast<std::uint64_t>(limits.max_diagram_periods)) {
    Exceeded(path, "axis values * passes * (options.transient_periods + options.periods)",
             std::to_string(periods),
             std::to_string(limits.max_diagram_periods) + " forcing periods per diagram");
  }
}

}  // namespace

void CheckSimulationLimits(const core::Model& model, const core::SimulationOptions& options,
                           std::uint64_t expected_samples, const ServiceLimits& limits) {
  // A run-up counts its periods at the higher of its two frequencies.
  const double period = options.ramp_to_frequency_hz
                            ? std::min(model.Period(), 1.0 / *options.ramp_to_frequency_hz)
                            : model.Period();
  CheckRunLimits(period, options.t_end_s, options.sample_dt_s, options.block_size,
                 expected_samples, limits);
}

void CheckSystemSimulationLimits(const core::SystemModel& system,
                                 const core::SystemSimulationOptions& options,
                                 std::uint64_t expected_samples, const ServiceLimits& limits) {
  CheckRunLimits(system.Period(), options.t_end_s, options.sample_dt_s, options.block_size,
                 expected_samples, limits);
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

void CheckSystemSteadyLimits(const core::SystemSteadyOptions& options,
                             const ServiceLimits& limits) {
  if (options.max_periods > limits.max_periods) {
    Exceeded("options.max_periods", "options.max_periods", std::to_string(options.max_periods),
             std::to_string(limits.max_periods));
  }
  // The averaging walks that many periods more, with the metrics observer on each.
  const std::int64_t walked = std::int64_t{options.max_periods} + options.average_periods;
  if (walked > limits.max_periods) {
    Exceeded("options.average_periods", "options.max_periods + options.average_periods",
             std::to_string(walked), std::to_string(limits.max_periods));
  }
}

void CheckSystemSweepLimits(const core::SweepAxis& inner, const core::SweepAxis* outer,
                            const core::SystemSteadyOptions& options, const ServiceLimits& limits) {
  const std::uint64_t outer_size = outer != nullptr ? outer->size() : 1;
  const std::uint64_t points = outer_size != 0 && inner.size() > UINT64_MAX / outer_size
                                   ? UINT64_MAX
                                   : inner.size() * outer_size;
  if (points > limits.max_sweep_points) {
    // The axis that asks for more points: the outer one when it alone is over the limit.
    const bool on_outer = outer != nullptr && outer_size > limits.max_sweep_points;
    const core::SweepAxis& axis = on_outer ? *outer : inner;
    const std::string name = on_outer ? "outer" : "inner";
    Exceeded(name + (axis.range ? ".range.steps" : ".values"), "sweep points",
             std::to_string(points),
             std::to_string(limits.max_sweep_points) + " points per sweep (max_sweep_points)");
  }
  CheckSystemSteadyLimits(options, limits);
}

void CheckSystemLyapunovLimits(const core::SystemLyapunovOptions& options, int coordinates,
                               const ServiceLimits& limits) {
  CheckLyapunovPeriods(options.transient_periods, options.periods, limits);
  // The gear pair's bound on the numbers returned: N strobe points' worth per state.
  const std::int64_t weight = std::int64_t{options.strobe_points} * coordinates;
  if (weight > limits.max_strobe_points) {
    Exceeded("options.strobe_points", "options.strobe_points * N (the system's coordinates)",
             std::to_string(weight), std::to_string(limits.max_strobe_points));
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

void CheckShootingLimits(const core::ShootingOptions& options, const ServiceLimits& limits) {
  if (options.samples_per_period > limits.max_samples_per_period) {
    Exceeded("options.samples_per_period", "options.samples_per_period",
             std::to_string(options.samples_per_period),
             std::to_string(limits.max_samples_per_period));
  }
  const std::int64_t orbit_samples =
      std::int64_t{options.multiplicity} * options.samples_per_period + 1;
  if (orbit_samples > limits.max_orbit_samples) {
    Exceeded("options.samples_per_period", "options.multiplicity * options.samples_per_period + 1",
             std::to_string(orbit_samples),
             std::to_string(limits.max_orbit_samples) + " samples per orbit");
  }
}

void CheckContinuationLimits(const core::ContinuationSpec& spec, const ServiceLimits& limits) {
  CheckBranchPoints(spec.max_points, limits);
  CheckSteadyLimits(spec.steady, limits);
}

void CheckSystemContinuationLimits(const core::SystemContinuationSpec& spec,
                                   const ServiceLimits& limits) {
  CheckBranchPoints(spec.max_points, limits);
  CheckSystemSteadyLimits(spec.steady, limits);
}

void CheckLyapunovLimits(const core::LyapunovOptions& options, const ServiceLimits& limits) {
  CheckLyapunovPeriods(options.transient_periods, options.periods, limits);
  if (options.strobe_points > limits.max_strobe_points) {
    Exceeded("options.strobe_points", "options.strobe_points", std::to_string(options.strobe_points),
             std::to_string(limits.max_strobe_points));
  }
}

void CheckDiagramLimits(const core::BifurcationSpec& spec, const ServiceLimits& limits) {
  CheckLyapunovLimits(spec.attractor, limits);
  CheckDiagramSize(spec.sweep.inner.size(), spec.sweep.inner.range.has_value(), spec.direction,
                   spec.attractor.transient_periods, spec.attractor.periods, limits);
}

void CheckSystemDiagramLimits(const core::SystemBifurcationSpec& spec, const ServiceLimits& limits) {
  CheckSystemLyapunovLimits(spec.attractor, spec.system.size(), limits);
  CheckDiagramSize(spec.axis.size(), spec.axis.range.has_value(), spec.direction,
                   spec.attractor.transient_periods, spec.attractor.periods, limits);
}

void CheckSpectrumLimits(const core::SpectrumOptions& options, int order_samples_per_period,
                         const ServiceLimits& limits) {
  if (options.periods > limits.max_simulated_periods) {
    Exceeded("spectrum.periods", "spectrum.periods", std::to_string(options.periods),
             core::FormatDouble(limits.max_simulated_periods) + " forcing periods");
  }
  const std::int64_t samples = std::int64_t{options.periods} * options.samples_per_period;
  if (static_cast<std::uint64_t>(samples) > limits.max_samples_per_simulation) {
    Exceeded("spectrum.samples_per_period", "spectrum.periods * spectrum.samples_per_period",
             std::to_string(samples),
             std::to_string(limits.max_samples_per_simulation) + " samples per simulation");
  }
  const std::int64_t orbit = std::int64_t{options.steady.max_multiplicity} * order_samples_per_period;
  if (static_cast<std::uint64_t>(orbit) > limits.max_samples_per_simulation) {
    Exceeded("options.max_multiplicity",
             "options.max_multiplicity * the order spectrum's samples per period (64 per "
             "natural period)",
             std::to_string(orbit),
             std::to_string(limits.max_samples_per_simulation) + " samples per simulation");
  }
}

void CheckGearboxLimits(std::uint64_t gears, const ServiceLimits& limits) {
  if (gears > limits.max_gearbox_gears) {
    Exceeded("gears", "gears", std::to_string(gears),
             std::to_string(limits.max_gearbox_gears) + " gears per gearbox");
  }
}

}  // namespace gearrattle::server
