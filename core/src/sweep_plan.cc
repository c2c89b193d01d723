#include "gearrattle/sweep_plan.h"

#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "gearrattle/model.h"

namespace gearrattle::core {
namespace {

constexpr int kMaxThreads = 1024;
constexpr double kMaxTeeth = 100000.0;

std::uint64_t SaturatingProduct(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a) {
    return std::numeric_limits<std::uint64_t>::max();
  }
  return a * b;
}

std::string Quoted(SweepParameter p) { return std::string(ToString(p)); }

// The axis's own rules: its values' (CheckAxisValues), integer teeth, a parameter that
// exists in the loading form of the base model.
void CheckAxis(const SweepAxis& axis, const std::string& path, const LoadingSpec& loading,
               ViolationCollector* v) {
  if (const std::optional<std::string> conflict = FormConflict(axis.parameter, loading)) {
    v->Add(path + ".parameter", Quoted(axis.parameter), *conflict);
  }
  const std::size_t before = v->violations().size();
  CheckAxisValues(axis, path, v);
  if (!IsIntegerParameter(axis.parameter)) return;
  if (axis.range.has_value()) {
    v->Add(path + ".range", Quoted(axis.parameter),
           "a list of values: a range does not give whole numbers of teeth");
    return;
  }
  if (v->violations().size() != before) return;  // a non-finite value was named already
  for (std::size_t i = 0; i < axis.values.size(); ++i) {
    const double value = axis.values[i];
    // Checked before the conversion to int, which is undefined outside int's range.
    if (value != std::round(value) || value < 1.0 || value > kMaxTeeth) {
      v->Add(path + ".values[" + std::to_string(i) + "]", FormatDouble(value),
             "an integer number of teeth in [1, 100000]");
      return;
    }
  }
}

// Two axes over one input, or over both forms of the amplitude, would have the outer
// value silently override the inner one: both axes are named.
void CheckAxesDiffer(const SweepAxis& inner, const SweepAxis& outer, ViolationCollector* v) {
  auto amplitude = [](SweepParameter p) {
    return p == SweepParameter::kLoadRatio || p == SweepParameter::kForceAmplitude;
  };
  if (inner.parameter != outer.parameter && !(amplitude(inner.parameter) && amplitude(outer.parameter))) {
    return;
  }
  const std::string why = inner.parameter == outer.parameter
                              ? "both axes vary it"
                              : "both axes set the amplitude F_p, as a load ratio and as a force";
  v->Add("inner.parameter", Quoted(inner.parameter),
         "an input other than the outer axis's (" + Quoted(outer.parameter) + "): " + why);
  v->Add("outer.parameter", Quoted(outer.parameter),
         "an input other than the inner axis's (" + Quoted(inner.parameter) + "): " + why);
}

}  // namespace

void CheckPointRanges(const std::vector<IndexRange>& points, std::uint64_t grid,
                      std::uint64_t inner_count, ContinuationDirection continuation,
                      ViolationCollector* v) {
  std::uint64_t previous_end = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const IndexRange& r = points[i];
    const std::string field = "points[" + std::to_string(i) + "]";
    std::string value = std::to_string(r.begin);
    value.insert(0, 1, '[');
    value += ", " + std::to_string(r.end) + ")";
    if (!(r.begin < r.end && r.end <= grid)) {
      v->Add(field, value, "begin < end <= " + std::to_string(grid) + " (the grid's points)");
      return;
    }
    if (r.begin < previous_end) {
      v->Add(field, value, "after the previous range, not overlapping it");
      return;
    }
    if (continuation != ContinuationDirection::kNone &&
        (r.begin % inner_count != 0 || r.end % inner_count != 0)) {
      v->Add(field, value,
             "whole inner lines under continuation (begin and end multiples of " +
                 std::to_string(inner_count) + ")");
      return;
    }
    previous_end = r.end;
  }
}

namespace {

void CheckSelection(const SweepSpec& spec, std::uint64_t grid, std::uint64_t inner_count,
                    ViolationCollector* v) {
  CheckPointRanges(spec.points, grid, inner_count, spec.continuation, v);
}


}  // namespace

void CheckAxisValues(const SweepAxis& axis, const std::string& path, ViolationCollector* v) {
  if (axis.range.has_value()) {
    if (!axis.values.empty()) {
      v->Add(path + ".values", std::to_string(axis.values.size()) + " values",
             "empty when a range is given (give a list or a range)");
    }
    v->RequireFinite(path + ".range.start", axis.range->start);
    v->RequireFinite(path + ".range.stop", axis.range->stop);
    if (axis.range->steps < 1) v->Add(path + ".range.steps", "0", "at least 1");
    return;
  }
  if (axis.values.empty()) {
    v->Add(path + ".values", "[]", "at least one value (or a range)");
    return;
  }
  for (std::size_t i = 0; i < axis.values.size(); ++i) {
    if (!std::isfinite(axis.values[i])) {
      v->Add(path + ".values[" + std::to_string(i) + "]", FormatDouble(axis.values[i]),
             "a finite number");
      return;
    }
  }
}

std::vector<double> AxisValues(const SweepAxis& axis) {
  if (!axis.range.has_value()) return axis.values;
  const LinearGrid& g = *axis.range;
  std::vector<double> values;
  values.reserve(g.steps);
  for (std::uint64_t i = 0; i < g.steps; ++i) {
    const double t = g.steps == 1 ? 0.0 : static_cast<double>(i) / static_cast<double>(g.steps - 1);
    values.push_back(i + 1 == g.steps && g.steps > 1 ? g.stop : g.start + (g.stop - g.start) * t);
  }
  return values;
}

SweepAxis SweepAxis::List(SweepParameter parameter, std::vector<double> values) {
  SweepAxis axis;
  axis.parameter = parameter;
  axis.values = std::move(values);
  return axis;
}

SweepAxis SweepAxis::Linear(SweepParameter parameter, double start, double stop,
                            std::uint64_t steps) {
  SweepAxis axis;
  axis.parameter = parameter;
  axis.range = LinearGrid{start, stop, steps};
  return axis;
}

std::uint64_t SweepAxis::size() const { return range ? range->steps : values.size(); }

std::uint64_t CountGridPoints(const SweepSpec& spec) {
  return SaturatingProduct(spec.inner.size(), spec.outer ? spec.outer->size() : 1);
}

SweepPlan::SweepPlan(SweepSpec spec) : spec_(std::move(spec)) {
  ViolationCollector v;
  CheckAxis(spec_.inner, "inner", spec_.loading, &v);
  if (spec_.outer) {
    CheckAxis(*spec_.outer, "outer", spec_.loading, &v);
    CheckAxesDiffer(spec_.inner, *spec_.outer, &v);
  }
  if (spec_.continuation != ContinuationDirection::kNone &&
      GroupOf(spec_.inner.parameter) == ParameterGroup::kInitialState) {
    v.Add("continuation", "forward/backward",
          "none when the inner axis varies the initial state (continuation sets it)");
  }
  v.RequireIntInRange("threads", spec_.threads, 1, kMaxThreads);
  spec_.steady.CheckInto(&v);
  const std::uint64_t grid = CountGridPoints(spec_);
  if (v.empty()) CheckSelection(spec_, grid, spec_.inner.size(), &v);
  v.ThrowIfAny();

  inner_values_ = AxisValues(spec_.inner);
  outer_values_ = spec_.outer ? AxisValues(*spec_.outer) : std::vector<double>{0.0};
  RejectNonFiniteInputs();
  std::vector<IndexRange> selected = spec_.points;
  if (selected.empty()) selected.push_back({0, grid});
  for (const IndexRange& r : selected) selected_size_ += r.end - r.begin;
  work_ = LayOutSweepWork<State>(selected, inner_values_.size(), spec_.continuation,
                                 [this](std::size_t outer) { return LineStart(outer); });
}

// An input that is not a finite number at the first point is one at every point: the axes'
// values are finite, so no axis sets it. That is a malformed request, not a grid of
// invalid points. Everything else a model may reject varies with the axes and is the
// points' own.
void SweepPlan::RejectNonFiniteInputs() const {
  const SweepPointInputs first = Point(0, 0, LineStart(0));
  try {
    ResolveModel(first.gear_pair, first.loading, first.damping_law);
  } catch (const InvalidInputError& error) {
    ViolationCollector v;
    for (const FieldViolation& f : error.violations()) {
      if (f.derived.empty() && (f.value == "nan" || f.value == "inf" || f.value == "-inf")) {
        v.Add(f.field, f.value, f.requirement);
      }
    }
    v.ThrowIfAny();
  }
}

std::uint64_t SweepPlan::grid_size() const {
  return static_cast<std::uint64_t>(inner_values_.size()) * outer_values_.size();
}

// The base initial state, with the outer axis's value when that axis varies it.
State SweepPlan::LineStart(std::size_t outer_index) const {
  ModelInputSpecs specs{spec_.gear_pair, spec_.loading, spec_.steady.initial_state};
  if (spec_.outer && GroupOf(spec_.outer->parameter) == ParameterGroup::kInitialState) {
    ApplySweepValue(spec_.outer->parameter, outer_values_[outer_index], &specs);
  }
  return specs.initial_state;
}

SweepPointInputs SweepPlan::Point(std::size_t outer_index, std::size_t inner_index,
                                  const State& start) const {
  SweepPointInputs point;
  point.index = static_cast<std::uint64_t>(outer_index) * inner_values_.size() + inner_index;
  point.inner_index = inner_index;
  point.outer_index = outer_index;
  point.inner_value = inner_values_[inner_index];
  point.outer_value = outer_values_[outer_index];
  ModelInputSpecs specs{spec_.gear_pair, spec_.loading, start};
  ApplySweepValue(spec_.inner.parameter, point.inner_value, &specs);
  // An outer axis over the initial state is in `start` already (LineStart): applied here
  // it would undo continuation along the line.
  if (spec_.outer && GroupOf(spec_.outer->parameter) != ParameterGroup::kInitialState) {
    ApplySweepValue(spec_.outer->parameter, point.outer_value, &specs);
  }
  point.gear_pair = specs.gear_pair;
  point.loading = specs.loading;
  point.damping_law = spec_.damping_law;
  point.steady = spec_.steady;
  point.steady.initial_state = specs.initial_state;
  return point;
}

std::optional<SweepWorkItem> SweepPlan::Walk(const SweepWorkItem& item, const PointSolver& solve,
                                             const Proceed& proceed) const {
  return WalkSweepItem(
      item, spec_.continuation, LineStart(item.outer_index),
      [&](std::size_t outer, std::size_t inner, const State& start) {
        return solve(Point(outer, inner, start));
      },
      proceed);
}

}  // namespace gearrattle::core
