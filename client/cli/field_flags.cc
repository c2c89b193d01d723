#include "field_flags.h"

#include <array>
#include <utility>

#include "input_schema.h"

namespace gearrattle::cli {
namespace {

// The commands' own fields, as declared in commands/*.cc.
constexpr std::array<std::pair<std::string_view, std::string_view>, 30> kCommandFlags{{
    {"t_end_s", "--t-end"},
    {"sample_dt_s", "--sample-dt"},
    {"sample_times_s", "--times"},
    {"chunk_samples", "--chunk-samples"},
    {"inner.parameter", "--param"},
    {"inner.values", "--values"},
    {"inner.range", "--from/--to/--steps"},
    {"inner.range.start", "--from"},
    {"inner.range.stop", "--to"},
    {"inner.range.steps", "--steps"},
    {"outer.parameter", "--outer-param"},
    {"outer.values", "--outer-values"},
    {"outer.range", "--outer-from/--outer-to/--outer-steps"},
    {"outer.range.steps", "--outer-steps"},
    {"continuation", "--continuation"},
    {"points", "--shards"},
    // continue
    {"continuation.parameter", "--param"},
    {"continuation.start", "--from"},
    {"continuation.stop", "--to"},
    {"continuation.max_points", "--max-points"},
    {"continuation.initial_step", "--initial-step"},
    {"continuation.max_step", "--max-step"},
    {"continuation.min_step", "--min-step"},
    // bifurcation
    {"axis.parameter", "--param"},
    {"axis.values", "--values"},
    {"axis.range", "--from/--to/--steps"},
    {"axis.range.start", "--from"},
    {"axis.range.stop", "--to"},
    {"axis.range.steps", "--steps"},
    {"direction", "--direction"},
}};

// A few flags at most, or none: naming every flag of the gear pair helps nobody.
constexpr std::size_t kMaxFlagsNamed = 4;

std::string FlagsOf(const InputField& field) {
  std::string flags = "--" + field.flag;
  if (!field.micrometre_flag.empty()) flags += "/--" + field.micrometre_flag;
  return flags;
}

}  // namespace

std::string FlagForField(std::string_view proto_field) {
  // "sample_times_s[3]" and "inner.values[0]" are set by the flag of the whole list.
  const std::size_t bracket = proto_field.find('[');
  if (bracket != std::string_view::npos) proto_field = proto_field.substr(0, bracket);
  if (const InputField* field = InputSchema::Get().FindByRequestPath(proto_field)) {
    return FlagsOf(*field);
  }
  for (const auto& [field, flag] : kCommandFlags) {
    if (field == proto_field) return std::string(flag);
  }
  // A message rather than a field ("model.loading.torques"): the flags inside it.
  std::string flags;
  std::size_t count = 0;
  const std::string prefix = std::string(proto_field) + ".";
  for (const InputField& field : InputSchema::Get().fields()) {
    if (!field.RequestPath().starts_with(prefix)) continue;
    flags += (flags.empty() ? "" : "/") + FlagsOf(field);
    ++count;
  }
  return count <= kMaxFlagsNamed ? flags : std::string();
}

}  // namespace gearrattle::cli
