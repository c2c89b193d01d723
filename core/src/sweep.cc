#include "gearrattle/sweep.h"

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>
#include <utility>

#include "gearrattle/input_error.h"
#include "gearrattle/model.h"

namespace gearrattle::core {
namespace {

constexpr std::array<std::pair<std::string_view, SweepParameter>, 14> kParameterNames{{
    {"load_ratio", SweepParameter::kLoadRatio},
    {"mean_force_n", SweepParameter::kMeanForce},
    {"force_amplitude_n", SweepParameter::kForceAmplitude},
    {"frequency_hz", SweepParameter::kFrequencyHz},
    {"phase_rad", SweepParameter::kPhase},
    {"mesh_stiffness_n_per_m", SweepParameter::kMeshStiffness},
    {"damping_ratio", SweepParameter::kDampingRatio},
    {"half_backlash_m", SweepParameter::kHalfBacklash},
    {"module_mm", SweepParameter::kModule},
    {"pressure_angle_deg", SweepParameter::kPressureAngle},
    {"pinion_inertia_kg_m2", SweepParameter::kPinionInertia},
    {"gear_inertia_kg_m2", SweepParameter::kGearInertia},
    {"pinion_teeth", SweepParameter::kPinionTeeth},
    {"gear_teeth", SweepParameter::kGearTeeth},
}};

bool IsForceParameter(SweepParameter p) {
  return p == SweepParameter::kLoadRatio || p == SweepParameter::kMeanForce ||
         p == SweepParameter::kForceAmplitude;
}
bool IsIntegerParameter(SweepParameter p) {
  return p == SweepParameter::kPinionTeeth || p == SweepParameter::kGearTeeth;
}

void CheckAxis(const SweepAxis& axis, const std::string& name, const SweepSpec& spec,
               ViolationCollector* v) {
  if (axis.values.empty()) {
    v->Add(name + ".values", "[]", "at least one value");
    return;
  }
  if (IsForceParameter(axis.parameter) && spec.loading.torques.has_value()) {
    v->Add(name + ".parameter", std::string(ToString(axis.parameter)),
           "a parameter other than a force when the loading is given as torques");
  }
  for (std::size_t i = 0; i < axis.values.size(); ++i) {
    const double value = axis.values[i];
    const std::string field = name + ".values[" + std::to_string(i) + "]";
    if (!std::isfinite(value)) {
      v->Add(field, FormatDouble(value), "a finite number");
      return;
    }
    // Checked before the conversion to int, which is undefined outside int's range.
    if (IsIntegerParameter(axis.parameter) &&
        (value != std::round(value) || value < 1.0 || value > 100000.0)) {
      v->Add(field, FormatDouble(value), "an integer number of teeth in [1, 100000]");
      return;
    }
  }
}

// One unit of work: a whole inner line (with continuation) or a single point.
struct WorkItem {
  std::size_t outer_index;
  std::size_t inner_begin;  // single point: inner_begin == inner_end - 1
  std::size_t inner_end;
};

}  // namespace

std::string_view ToString(SweepParameter parameter) {
  for (const auto& [name, value] : kParameterNames) {
    if (value == parameter) return name;
  }
  return "unknown";
}

std::optional<SweepParameter> SweepParameterFromString(std::string_view text) {
  for (const auto& [name, value] : kParameterNames) {
    if (name == text) return value;
  }
  return std::nullopt;
}

SweepAxis SweepAxis::Linear(SweepParameter parameter, double from, double to, int steps) {
  SweepAxis axis{parameter, {}};
  if (steps < 1) return axis;
  axis.values.reserve(static_cast<std::size_t>(steps));
  for (int i = 0; i < steps; ++i) {
    // from + i h loses the end point to rounding; interpolate from both ends instead.
    const double t = steps == 1 ? 0.0 : static_cast<double>(i) / (steps - 1);
    axis.values.push_back(i == steps - 1 && steps > 1 ? to : from + (to - from) * t);
  }
  return axis;
}

void ApplySweepValue(SweepParameter parameter, double value, GearPairSpec* g, LoadingSpec* l) {
  switch (parameter) {
    case SweepParameter::kLoadRatio:
      l->load_ratio = value;
      l->force_amplitude_n.reset();
      break;
    case SweepParameter::kMeanForce: l->mean_force_n = value; break;
    case SweepParameter::kForceAmplitude:
      l->force_amplitude_n = value;
      l->load_ratio.reset();
      break;
    case SweepParameter::kFrequencyHz: l->frequency_hz = value; break;
    case SweepParameter::kPhase: l->phase_rad = value; break;
    case SweepParameter::kMeshStiffness: g->mesh_stiffness_n_per_m = value; break;
    case SweepParameter::kDampingRatio: g->damping_ratio = value; break;
    case SweepParameter::kHalfBacklash: g->half_backlash_m = value; break;
    case SweepParameter::kModule: g->module_mm = value; break;
    case SweepParameter::kPressureAngle: g->pressure_angle_deg = value; break;
    case SweepParameter::kPinionInertia: g->pinion_inertia_kg_m2 = value; break;
    case SweepParameter::kGearInertia: g->gear_inertia_kg_m2 = value; break;
    case SweepParameter::kPinionTeeth: g->pinion_teeth = static_cast<int>(std::lround(value)); break;
    case SweepParameter::kGearTeeth: g->gear_teeth = static_cast<int>(std::lround(value)); break;
  }
}

SweepSummary RunSweep(const SweepSpec& spec, const CancellationToken* cancel,
                      const SweepCallback& on_point) {
  ViolationCollector violations;
  CheckAxis(spec.inner, "sweep.inner", spec, &violations);
  if (spec.outer) CheckAxis(*spec.outer, "sweep.outer", spec, &violations);
  violations.RequireIntInRange("sweep.threads", spec.threads, 1, 1024);
  std::string steady_error;
  if (!spec.steady.IsValid(&steady_error)) violations.Add("sweep.steady", "", steady_error);
  if (spec.outer) {
    // Two axes over the same input, or over both forms of the amplitude, would have the
    // outer value silently override the inner one.
    const SweepParameter a = spec.inner.parameter, c = spec.outer->parameter;
    const bool both_amplitude = (a == SweepParameter::kLoadRatio || a == SweepParameter::kForceAmplitude) &&
                                (c == SweepParameter::kLoadRatio || c == SweepParameter::kForceAmplitude);
    if (a == c || both_amplitude) {
      violations.Add("sweep.outer.parameter", std::string(ToString(c)),
                     "an input other than the inner axis's (" + std::string(ToString(a)) + ")");
    }
  }
  violations.ThrowIfAny();

  const auto started = std::chrono::steady_clock::now();
  const std::size_t inner_count = spec.inner.values.size();
  const std::size_t outer_count = spec.outer ? spec.outer->values.size() : 1;
  SweepSummary summary;
  summary.points.resize(inner_count * outer_count);

  std::vector<WorkItem> work;
  for (std::size_t o = 0; o < outer_count; ++o) {
    if (spec.continuation == ContinuationDirection::kNone) {
      for (std::size_t i = 0; i < inner_count; ++i) work.push_back({o, i, i + 1});
    } else {
      work.push_back({o, 0, inner_count});
    }
  }

  std::mutex callback_mutex;
  std::atomic<std::size_t> next_item{0};
  std::atomic<bool> cancelled{false};

  auto solve_point = [&](std::size_t o, std::size_t i, const State& start) -> SweepPoint& {
    SweepPoint& point = summary.points[o * inner_count + i];
    point.index = o * inner_count + i;
    point.inner_index = i;
    point.outer_index = o;
    point.inner_value = spec.inner.values[i];
    point.outer_value = spec.outer ? spec.outer->values[o] : 0.0;
    GearPairSpec gear_pair = spec.gear_pair;
    LoadingSpec loading = spec.loading;
    ApplySweepValue(spec.inner.parameter, point.inner_value, &gear_pair, &loading);
    if (spec.outer) ApplySweepValue(spec.outer->parameter, point.outer_value, &gear_pair, &loading);
    try {
      const ResolvedModel resolved = ResolveModel(gear_pair, loading, spec.damping_law);
      SteadyStateOptions options = spec.steady;
      options.initial_state = start;
      point.result = SolveSteadyState(resolved.model, options, cancel);
    } catch (const InvalidInputError& error) {
      point.valid = false;
      point.error = error.what();
    }
    if (point.result.outcome == SteadyOutcome::kCancelled) cancelled = true;
    if (on_point && !cancelled) {
      std::lock_guard lock(callback_mutex);
      on_point(point);
    }
    return point;
  };

  auto worker = [&] {
    for (;;) {
      if (IsCancelled(cancel)) {
        cancelled = true;
        return;
      }
      const std::size_t item_index = next_item.fetch_add(1);
      if (item_index >= work.size()) return;
      const WorkItem& item = work[item_index];
      State start = spec.steady.initial_state;
      const bool backward = spec.continuation == ContinuationDirection::kBackward;
      for (std::size_t step = item.inner_begin; step < item.inner_end; ++step) {
        if (IsCancelled(cancel)) {
          cancelled = true;
          return;
        }
        const std::size_t i = backward ? item.inner_end - 1 - (step - item.inner_begin) : step;
        const SweepPoint& point = solve_point(item.outer_index, i, start);
        // Continuation: the next point starts from this one's strobe state, if it has one.
        if (point.valid && point.result.converged() && !point.result.poincare_points.empty()) {
          start = point.result.poincare_points.back();
        } else {
          start = spec.steady.initial_state;
        }
      }
    }
  };

  const int thread_count =
      static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(spec.threads), work.size()));
  if (thread_count <= 1) {
    worker();
  } else {
    std::vector<std::jthread> threads;
    threads.reserve(static_cast<std::size_t>(thread_count));
    for (int t = 0; t < thread_count; ++t) threads.emplace_back(worker);
  }
  summary.cancelled = cancelled || IsCancelled(cancel);
  summary.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace gearrattle::core
