#include "model_params_json.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>
#include <variant>
#include <vector>

#include "errors.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

struct DoubleKey {
  std::optional<double> ModelInputs::*member;
  double divisor;  // value in the file / divisor = SI value (1e6 for micrometres)
};
using IntKey = std::optional<int> ModelInputs::*;
using TextKey = std::optional<std::string> ModelInputs::*;
using KeyBinding = std::variant<DoubleKey, IntKey, TextKey>;

struct NamedKey {
  const char* name;
  KeyBinding binding;
};

// Canonical names first in each group of aliases; ModelInputsFromJson accepts them all.
const std::vector<NamedKey>& KnownKeys() {
  static const std::vector<NamedKey> keys = {
      {"damping", &ModelInputs::damping},
      {"mean_force", DoubleKey{&ModelInputs::mean_force_n, 1.0}},
      {"mean_force_n", DoubleKey{&ModelInputs::mean_force_n, 1.0}},
      {"load_ratio", DoubleKey{&ModelInputs::load_ratio, 1.0}},
      {"alpha", DoubleKey{&ModelInputs::load_ratio, 1.0}},
      {"force_amplitude", DoubleKey{&ModelInputs::force_amplitude_n, 1.0}},
      {"force_amplitude_n", DoubleKey{&ModelInputs::force_amplitude_n, 1.0}},
      {"driving_mean_torque", DoubleKey{&ModelInputs::driving_mean_torque_nm, 1.0}},
      {"driving_mean_torque_nm", DoubleKey{&ModelInputs::driving_mean_torque_nm, 1.0}},
      {"driving_mean_nm", DoubleKey{&ModelInputs::driving_mean_torque_nm, 1.0}},
      {"driving_torque_amplitude", DoubleKey{&ModelInputs::driving_torque_amplitude_nm, 1.0}},
      {"driving_torque_amplitude_nm", DoubleKey{&ModelInputs::driving_torque_amplitude_nm, 1.0}},
      {"driving_amplitude_nm", DoubleKey{&ModelInputs::driving_torque_amplitude_nm, 1.0}},
      {"load_mean_torque", DoubleKey{&ModelInputs::load_mean_torque_nm, 1.0}},
      {"load_mean_torque_nm", DoubleKey{&ModelInputs::load_mean_torque_nm, 1.0}},
      {"load_mean_nm", DoubleKey{&ModelInputs::load_mean_torque_nm, 1.0}},
      {"load_torque_amplitude", DoubleKey{&ModelInputs::load_torque_amplitude_nm, 1.0}},
      {"load_torque_amplitude_nm", DoubleKey{&ModelInputs::load_torque_amplitude_nm, 1.0}},
      {"load_amplitude_nm", DoubleKey{&ModelInputs::load_torque_amplitude_nm, 1.0}},
      {"frequency_hz", DoubleKey{&ModelInputs::frequency_hz, 1.0}},
      {"phase_rad", DoubleKey{&ModelInputs::phase_rad, 1.0}},
      {"module_mm", DoubleKey{&ModelInputs::module_mm, 1.0}},
      {"pinion_teeth", &ModelInputs::pinion_teeth},
      {"gear_teeth", &ModelInputs::gear_teeth},
      {"pinion_inertia", DoubleKey{&ModelInputs::pinion_inertia_kg_m2, 1.0}},
      {"pinion_inertia_kg_m2", DoubleKey{&ModelInputs::pinion_inertia_kg_m2, 1.0}},
      {"gear_inertia", DoubleKey{&ModelInputs::gear_inertia_kg_m2, 1.0}},
      {"gear_inertia_kg_m2", DoubleKey{&ModelInputs::gear_inertia_kg_m2, 1.0}},
      {"pressure_angle_deg", DoubleKey{&ModelInputs::pressure_angle_deg, 1.0}},
      {"half_backlash_m", DoubleKey{&ModelInputs::half_backlash_m, 1.0}},
      {"half_backlash_um", DoubleKey{&ModelInputs::half_backlash_m, 1e6}},
      {"mesh_stiffness", DoubleKey{&ModelInputs::mesh_stiffness_n_per_m, 1.0}},
      {"mesh_stiffness_n_per_m", DoubleKey{&ModelInputs::mesh_stiffness_n_per_m, 1.0}},
      {"damping_ratio", DoubleKey{&ModelInputs::damping_ratio, 1.0}},
      {"x0_m", DoubleKey{&ModelInputs::x0_m, 1.0}},
      {"x0_um", DoubleKey{&ModelInputs::x0_m, 1e6}},
      {"v0_m_s", DoubleKey{&ModelInputs::v0_m_s, 1.0}},
      {"v0", DoubleKey{&ModelInputs::v0_m_s, 1.0}},
      {"solver", &ModelInputs::solver},
      {"cvode_method", &ModelInputs::cvode_method},
      {"rtol", DoubleKey{&ModelInputs::relative_tolerance, 1.0}},
      {"relative_tolerance", DoubleKey{&ModelInputs::relative_tolerance, 1.0}},
      {"atol_m", DoubleKey{&ModelInputs::absolute_tolerance_m, 1.0}},
      {"absolute_tolerance_m", DoubleKey{&ModelInputs::absolute_tolerance_m, 1.0}},
      {"max_periods", &ModelInputs::max_periods},
      {"max_multiplicity", &ModelInputs::max_multiplicity},
  };
  return keys;
}

// "Half-Backlash-um" -> "half_backlash_um": flag spellings work as keys.
std::string NormalizeKey(const std::string& key) {
  std::string normal;
  for (char c : key) {
    if (c == '-') c = '_';
    normal += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return normal;
}

const NamedKey* FindKey(const std::string& normal_key) {
  for (const NamedKey& known : KnownKeys()) {
    if (normal_key == known.name) return &known;
  }
  return nullptr;
}

// A stable identity of the destination field, to detect one field given under two names.
const void* MemberIdentity(const ModelInputs& inputs, const KeyBinding& binding) {
  return std::visit(
      [&inputs](const auto& key) -> const void* {
        using Key = std::decay_t<decltype(key)>;
        if constexpr (std::is_same_v<Key, DoubleKey>) {
          return &(inputs.*(key.member));
        } else {
          return &(inputs.*key);
        }
      },
      binding);
}

void Store(const Json& value, const KeyBinding& binding, const std::string& where,
           ModelInputs* inputs) {
  if (const auto* key = std::get_if<DoubleKey>(&binding)) {
    if (!value.is_number()) throw UsageError(where + " must be a number, got " + value.dump());
    inputs->*(key->member) = value.get<double>() / key->divisor;
  } else if (const auto* int_key = std::get_if<IntKey>(&binding)) {
    const bool integral =
        value.is_number_integer() ||
        (value.is_number_float() && value.get<double>() == std::floor(value.get<double>()) &&
         std::abs(value.get<double>()) < 2e9);
    if (!integral) throw UsageError(where + " must be a whole number, got " + value.dump());
    inputs->*(*int_key) = static_cast<int>(value.get<double>());
  } else {
    if (!value.is_string()) throw UsageError(where + " must be a string, got " + value.dump());
    inputs->*(std::get<TextKey>(binding)) = value.get<std::string>();
  }
}

}  // namespace

ModelInputs ModelInputsFromJson(const Json& params, const std::string& context) {
  if (!params.is_object()) {
    throw UsageError(context + " must be a JSON object, got " + params.dump());
  }
  ModelInputs inputs;
  std::set<const void*> given;
  for (const auto& [key, value] : params.items()) {
    const std::string where = context + "." + key;
    if (value.is_null()) continue;  // null reads as "unset": the server's default
    const NamedKey* known = FindKey(NormalizeKey(key));
    if (known == nullptr) {
      // The canonical names only (the first of each group of aliases), to keep it short.
      std::string names;
      std::set<const void*> listed;
      for (const NamedKey& candidate : KnownKeys()) {
        if (listed.insert(MemberIdentity(inputs, candidate.binding)).second) {
          names += std::string(" ") + candidate.name;
        }
      }
      throw UsageError(where + ": unknown parameter; known:" + names);
    }
    if (!given.insert(MemberIdentity(inputs, known->binding)).second) {
      throw UsageError(where + ": the same parameter is given twice (under another name)");
    }
    Store(value, known->binding, where, &inputs);
  }
  try {
    ValidateModelInputs(inputs);
  } catch (const UsageError& error) {
    throw UsageError(context + ": " + error.what());
  }
  return inputs;
}

Json ParamsJsonFromSpec(const v1::ModelSpec& spec, const v1::SteadyOptions& options) {
  Json params = Json::object();
  params["damping"] = DampingLawName(spec.damping());

  const v1::GearPair& pair = spec.gear_pair();
  if (pair.has_module_mm()) params["module_mm"] = pair.module_mm();
  if (pair.has_pinion_teeth()) params["pinion_teeth"] = pair.pinion_teeth();
  if (pair.has_gear_teeth()) params["gear_teeth"] = pair.gear_teeth();
  if (pair.has_pinion_inertia_kg_m2()) params["pinion_inertia"] = pair.pinion_inertia_kg_m2();
  if (pair.has_gear_inertia_kg_m2()) params["gear_inertia"] = pair.gear_inertia_kg_m2();
  if (pair.has_pressure_angle_deg()) params["pressure_angle_deg"] = pair.pressure_angle_deg();
  if (pair.has_half_backlash_m()) params["half_backlash_m"] = pair.half_backlash_m();
  if (pair.has_mesh_stiffness_n_per_m()) params["mesh_stiffness"] = pair.mesh_stiffness_n_per_m();
  if (pair.has_damping_ratio()) params["damping_ratio"] = pair.damping_ratio();

  const v1::Loading& loading = spec.loading();
  switch (loading.amplitude_case()) {
    case v1::Loading::kTorques:
      params["driving_mean_torque"] = loading.torques().driving_mean_nm();
      params["driving_torque_amplitude"] = loading.torques().driving_amplitude_nm();
      params["load_mean_torque"] = loading.torques().load_mean_nm();
      params["load_torque_amplitude"] = loading.torques().load_amplitude_nm();
      break;
    case v1::Loading::kLoadRatio:
      if (loading.has_mean_force_n()) params["mean_force"] = loading.mean_force_n();
      params["load_ratio"] = loading.load_ratio();
      break;
    case v1::Loading::kForceAmplitudeN:
      if (loading.has_mean_force_n()) params["mean_force"] = loading.mean_force_n();
      params["force_amplitude"] = loading.force_amplitude_n();
      break;
    case v1::Loading::AMPLITUDE_NOT_SET:
      if (loading.has_mean_force_n()) params["mean_force"] = loading.mean_force_n();
      break;
  }
  if (loading.has_frequency_hz()) params["frequency_hz"] = loading.frequency_hz();
  if (loading.has_phase_rad()) params["phase_rad"] = loading.phase_rad();

  params["x0_m"] = spec.initial_state().x_m();
  params["v0_m_s"] = spec.initial_state().v_m_s();

  const v1::SolverOptions& solver = spec.solver();
  params["solver"] = SolverKindName(solver.kind());
  if (solver.kind() == v1::SOLVER_KIND_CVODE) {
    // The CVODE settings mean nothing to the exact solver and would be refused on reading.
    params["cvode_method"] = CvodeMethodName(solver.cvode_method());
    if (solver.has_relative_tolerance()) params["rtol"] = solver.relative_tolerance();
    if (solver.has_absolute_tolerance_m()) params["atol_m"] = solver.absolute_tolerance_m();
  }
  if (options.has_max_periods()) params["max_periods"] = options.max_periods();
  if (options.has_max_multiplicity()) params["max_multiplicity"] = options.max_multiplicity();
  return params;
}

v1::ModelSpec MergeOverDefaults(const v1::ModelSpec& defaults, const v1::ModelSpec& request) {
  v1::ModelSpec merged = defaults;
  merged.MergeFrom(request);  // set fields and oneof cases of `request` win
  if (request.loading().amplitude_case() == v1::Loading::kTorques &&
      !request.loading().has_mean_force_n()) {
    merged.mutable_loading()->clear_mean_force_n();
  }
  // Enums equal to UNSPECIFIED are "unset" in proto3 and do not merge; the default stands.
  return merged;
}

}  // namespace gearrattle::cli
