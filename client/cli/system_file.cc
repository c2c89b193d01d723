#include "system_file.h"

#include <initializer_list>
#include <string_view>

#include "errors.h"

namespace gearrattle::cli {
namespace v1 = gearrattle::v1;
namespace {

// Every key of `object` is one of `known`.
void RequireKeys(const Json& object, std::initializer_list<std::string_view> known,
                 const std::string& where) {
  if (!object.is_object()) throw UsageError(where + " must be a JSON object");
  for (const auto& [key, value] : object.items()) {
    bool found = false;
    std::string list;
    for (const std::string_view k : known) {
      found = found || key == k;
      list += (list.empty() ? "" : ", ") + std::string(k);
    }
    if (!found) throw UsageError(where + ": unknown key '" + key + "' (known: " + list + ")");
  }
}

double Number(const Json& value, const std::string& where) {
  if (!value.is_number()) throw UsageError(where + " must be a number");
  return value.get<double>();
}

void Numbers(const Json& value, const std::string& where,
             google::protobuf::RepeatedField<double>* out) {
  if (!value.is_array()) throw UsageError(where + " must be a list of numbers");
  for (std::size_t i = 0; i < value.size(); ++i) {
    out->Add(Number(value[i], where + "[" + std::to_string(i) + "]"));
  }
}

void Matrix(const Json& value, const std::string& where,
            google::protobuf::RepeatedPtrField<v1::MatrixRow>* out) {
  if (!value.is_array()) throw UsageError(where + " must be a list of rows (lists of numbers)");
  for (std::size_t i = 0; i < value.size(); ++i) {
    Numbers(value[i], where + "[" + std::to_string(i) + "]", out->Add()->mutable_values());
  }
}

std::string Text(const Json& value, const std::string& where) {
  if (!value.is_string()) throw UsageError(where + " must be a string");
  return value.get<std::string>();
}

void Clearance(const Json& c, const std::string& where, v1::SystemClearance* out) {
  RequireKeys(c, {"name", "direction", "upper", "lower", "stiffness", "damping"}, where);
  if (c.contains("name")) out->set_name(Text(c["name"], where + ".name"));
  if (c.contains("direction")) Numbers(c["direction"], where + ".direction", out->mutable_direction());
  if (c.contains("upper")) out->set_upper(Number(c["upper"], where + ".upper"));
  if (c.contains("lower")) out->set_lower(Number(c["lower"], where + ".lower"));
  if (c.contains("stiffness")) out->set_stiffness(Number(c["stiffness"], where + ".stiffness"));
  if (c.contains("damping")) out->set_damping(Number(c["damping"], where + ".damping"));
}

void Forcing(const Json& f, const std::string& where, v1::SystemForcing* out) {
  RequireKeys(f, {"frequency_hz", "mean", "harmonics"}, where);
  if (f.contains("frequency_hz")) {
    out->set_frequency_hz(Number(f["frequency_hz"], where + ".frequency_hz"));
  }
  if (f.contains("mean")) Numbers(f["mean"], where + ".mean", out->mutable_mean());
  if (!f.contains("harmonics")) return;
  const Json& harmonics = f["harmonics"];
  if (!harmonics.is_array()) throw UsageError(where + ".harmonics must be a list of objects");
  for (std::size_t j = 0; j < harmonics.size(); ++j) {
    const std::string at = where + ".harmonics[" + std::to_string(j) + "]";
    const Json& h = harmonics[j];
    RequireKeys(h, {"order", "amplitude", "phase_rad"}, at);
    v1::SystemHarmonic* harmonic = out->add_harmonics();
    if (h.contains("order")) {
      if (!h["order"].is_number_integer()) throw UsageError(at + ".order must be a whole number");
      harmonic->set_order(h["order"].get<int>());
    }
    if (h.contains("amplitude")) Numbers(h["amplitude"], at + ".amplitude", harmonic->mutable_amplitude());
    if (h.contains("phase_rad")) Numbers(h["phase_rad"], at + ".phase_rad", harmonic->mutable_phase_rad());
  }
}

Json ToJson(const google::protobuf::RepeatedField<double>& values) {
  return Json(std::vector<double>(values.begin(), values.end()));
}

Json ToJson(const google::protobuf::RepeatedPtrField<v1::MatrixRow>& rows) {
  Json out = Json::array();
  for (const v1::MatrixRow& row : rows) out.push_back(ToJson(row.values()));
  return out;
}

}  // namespace

v1::SystemSpec SystemSpecFromJson(const Json& file, const std::string& where) {
  RequireKeys(file, {"coordinates", "mass", "stiffness", "damping", "clearances", "forcing",
                     "initial_state"},
              where);
  v1::SystemSpec spec;
  if (file.contains("coordinates")) {
    const Json& names = file["coordinates"];
    if (!names.is_array()) throw UsageError(where + ": coordinates must be a list of names");
    for (std::size_t i = 0; i < names.size(); ++i) {
      spec.add_coordinates(Text(names[i], where + ": coordinates[" + std::to_string(i) + "]"));
    }
  }
  for (const auto& [key, matrix] :
       {std::pair{"mass", spec.mutable_mass()}, std::pair{"stiffness", spec.mutable_stiffness()},
        std::pair{"damping", spec.mutable_damping()}}) {
    if (file.contains(key)) Matrix(file[key], where + ": " + key, matrix);
  }
  if (file.contains("clearances")) {
    const Json& clearances = file["clearances"];
    if (!clearances.is_array()) throw UsageError(where + ": clearances must be a list of objects");
    for (std::size_t e = 0; e < clearances.size(); ++e) {
      Clearance(clearances[e], where + ": clearances[" + std::to_string(e) + "]",
                spec.add_clearances());
    }
  }
  if (file.contains("forcing")) Forcing(file["forcing"], where + ": forcing", spec.mutable_forcing());
  if (file.contains("initial_state")) {
    const Json& s = file["initial_state"];
    const std::string at = where + ": initial_state";
    RequireKeys(s, {"q", "v"}, at);
    if (s.contains("q")) Numbers(s["q"], at + ".q", spec.mutable_initial_state()->mutable_q());
    if (s.contains("v")) Numbers(s["v"], at + ".v", spec.mutable_initial_state()->mutable_v());
  }
  return spec;
}

Json SystemSpecToJson(const v1::SystemSpec& spec) {
  Json out = Json::object();
  out["coordinates"] = std::vector<std::string>(spec.coordinates().begin(), spec.coordinates().end());
  out["mass"] = ToJson(spec.mass());
  if (!spec.stiffness().empty()) out["stiffness"] = ToJson(spec.stiffness());
  if (!spec.damping().empty()) out["damping"] = ToJson(spec.damping());
  Json clearances = Json::array();
  for (const v1::SystemClearance& c : spec.clearances()) {
    Json e = Json::object();
    e["name"] = c.name();
    e["direction"] = ToJson(c.direction());
    if (c.has_upper()) e["upper"] = c.upper();
    if (c.has_lower()) e["lower"] = c.lower();
    e["stiffness"] = c.stiffness();
    e["damping"] = c.damping();
    clearances.push_back(std::move(e));
  }
  out["clearances"] = std::move(clearances);
  Json forcing = Json::object();
  forcing["frequency_hz"] = spec.forcing().frequency_hz();
  if (!spec.forcing().mean().empty()) forcing["mean"] = ToJson(spec.forcing().mean());
  Json harmonics = Json::array();
  for (const v1::SystemHarmonic& h : spec.forcing().harmonics()) {
    Json j = Json::object();
    j["order"] = h.order();
    j["amplitude"] = ToJson(h.amplitude());
    if (!h.phase_rad().empty()) j["phase_rad"] = ToJson(h.phase_rad());
    harmonics.push_back(std::move(j));
  }
  forcing["harmonics"] = std::move(harmonics);
  out["forcing"] = std::move(forcing);
  if (spec.has_initial_state()) {
    out["initial_state"] = {{"q", ToJson(spec.initial_state().q())},
                            {"v", ToJson(spec.initial_state().v())}};
  }
  return out;
}

}  // namespace gearrattle::cli
