#include "gearbox_file.h"

#include "errors.h"
#include "input_schema.h"
#include "params_json.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

bool IsSteadyOption(const std::string& key) {
  const InputField* field = InputSchema::Get().Find(key, nullptr);
  return field != nullptr && field->root == InputRoot::kSteady;
}

}  // namespace

v1::GearboxRequest GearboxRequestFromJson(const Json& file, const std::string& path) {
  if (!file.is_object()) throw UsageError(path + ": must be a JSON object");
  for (const auto& [key, value] : file.items()) {
    if (key != "common" && key != "gears") {
      throw UsageError(path + ": unknown key '" + key + "' (known: common, gears)");
    }
  }
  const Json common = file.value("common", Json::object());
  if (!common.is_object()) throw UsageError(path + ": \"common\" must be an object of params");
  if (!file.contains("gears") || !file["gears"].is_array() || file["gears"].empty()) {
    throw UsageError(path + ": \"gears\" must be a non-empty list of gears");
  }
  v1::GearboxRequest out;
  const ModelInputs shared = ModelInputsFromJson(common, path + ": common");
  *out.mutable_options() = ToSteadyOptions(shared);
  const Json& gears = file["gears"];
  for (std::size_t i = 0; i < gears.size(); ++i) {
    const std::string where = path + ": gears[" + std::to_string(i) + "]";
    const Json& gear = gears[i];
    if (!gear.is_object()) throw UsageError(where + " must be an object");
    Json params = common;
    std::string name;
    for (const auto& [key, value] : gear.items()) {
      if (key == "name") {
        if (!value.is_string()) throw UsageError(where + ".name must be a string");
        name = value.get<std::string>();
        continue;
      }
      if (IsSteadyOption(key)) {
        throw UsageError(where + "." + key +
                         ": steady options hold for the whole gearbox; put them in \"common\"");
      }
      params[key] = value;  // the gear's own value wins
    }
    v1::GearboxGear* out_gear = out.add_gears();
    out_gear->set_name(name);
    *out_gear->mutable_model() = ToModelSpec(ModelInputsFromJson(params, where));
  }
  return out;
}

Json GearboxFileOfGears(const std::vector<std::pair<std::string, Json>>& named_params) {
  Json file = Json::parse(R"({"common": {}, "gears": []})");
  for (const auto& [name, params] : named_params) {
    Json gear = Json::object();
    gear["name"] = name;
    for (const auto& [key, value] : params.items()) {
      (IsSteadyOption(key) ? file["common"][key] : gear[key]) = value;
    }
    file["gears"].push_back(std::move(gear));
  }
  return file;
}

Json GearboxFileJson(const v1::GearboxRequest& request) {
  Json file = Json::object();
  file["common"] = ParamsJsonFromSpec(v1::ModelSpec(), request.options());
  Json gears = Json::array();
  for (const v1::GearboxGear& gear : request.gears()) {
    Json entry = Json::object();
    entry["name"] = gear.name();
    const Json params = ParamsJsonFromSpec(gear.model(), v1::SteadyOptions());
    for (const auto& [key, value] : params.items()) entry[key] = value;
    gears.push_back(std::move(entry));
  }
  file["gears"] = std::move(gears);
  return file;
}

}  // namespace gearrattle::cli
