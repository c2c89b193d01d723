#include "kind_support.h"

#include <set>

namespace gearrattle::cli::kinds {

bool DescribesAnyRun(const std::string& key) {
  static const std::set<std::string> keys = {
      "params",  "kind",     "name",       "cache_key",  "cache_hit",
      "message", "resolved", "statistics", "tolerances", "wall_time_s",
  };
  return keys.count(key) > 0;
}

namespace {

// DescribesAnyRun's keys, "system" and "driveline": a system result's printed copy of the
// request's system or driveline (its params hold the same).
bool DescribesSystemRun(const std::string& key, const Json&) {
  return DescribesAnyRun(key) || key == "system" || key == "driveline";
}

}  // namespace

ResultKind SystemVariantOf(ResultKind base, const char* name,
                           const std::vector<ToleranceRule>& (*tolerances)()) {
  base.name = name;
  base.tolerances = tolerances;
  if (!base.has_rows()) base.describes = &DescribesSystemRun;
  return base;
}

bool HasKind(const Json& output, const char* kind) {
  const auto found = output.find("kind");
  return found != output.end() && found->is_string() && *found == kind;
}

bool IsParameterCopy(const std::string& key, const Json& output, const char* parameter_key) {
  const auto found = output.find(parameter_key);
  return found != output.end() && found->is_string() && *found == key;
}

ToleranceContext ContextOf(const gearrattle::v1::ResolvedModel& model) {
  ToleranceContext context;
  // The fallbacks only matter for a server that leaves the resolved model empty.
  context.half_backlash_m = model.half_backlash_m() > 0 ? model.half_backlash_m() : 50e-6;
  context.natural_frequency_rad_s =
      model.natural_frequency_rad_s() > 0 ? model.natural_frequency_rad_s() : 1.0;
  return context;
}

}  // namespace gearrattle::cli::kinds
