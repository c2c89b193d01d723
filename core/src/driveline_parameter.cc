#include "gearrattle/driveline_parameter.h"

#include <algorithm>
#include <charconv>
#include <cstdlib>

namespace gearrattle::core {
namespace {

constexpr std::string_view kForms =
    "speed_rpm, excitation_scale, bodies[I].drag_torque_nm|viscous_drag_nm_s|load_torque_nm|"
    "drive_torque_nm|inertia_kg_m2, couplings[I].stiffness_nm_per_rad|damping_nm_s_per_rad, "
    "couplings[I].drive_stages[J]|coast_stages[J].knee_rad|stiffness_nm_per_rad|"
    "damping_nm_s_per_rad, meshes[I].half_backlash_m|mesh_stiffness_n_per_m|damping_ratio "
    "(I an index or a name)";

[[noreturn]] void Refuse(const std::string& field, std::string_view path, const std::string& why) {
  ViolationCollector v;
  v.Add(field, "'" + std::string(path) + "'", why);
  v.ThrowIfAny();
  std::abort();  // ThrowIfAny threw
}

// "name[I]" at the front of `rest`: the index (a number, or a name among `names`), and
// `rest` moved past "]" (and a following ".").
template <class Item>
int Index(std::string_view* rest, std::string_view list, const std::vector<Item>& items,
          const std::string& field, std::string_view path) {
  const std::string open = std::string(list) + "[";
  if (rest->substr(0, open.size()) != open) Refuse(field, path, std::string("one of ") + std::string(kForms));
  const std::size_t close = rest->find(']');
  if (close == std::string_view::npos) Refuse(field, path, "a closing ']'");
  const std::string key(rest->substr(open.size(), close - open.size()));
  *rest = rest->substr(close + 1);
  if (!rest->empty() && rest->front() == '.') *rest = rest->substr(1);
  const bool number = !key.empty() && std::all_of(key.begin(), key.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (number) {
    std::size_t i = 0;
    const auto [end, error] = std::from_chars(key.data(), key.data() + key.size(), i);
    if (error == std::errc() && end == key.data() + key.size() && i < items.size()) return static_cast<int>(i);
    Refuse(field, path, "an index below " + std::to_string(items.size()) + " in " + std::string(list));
  }
  if constexpr (requires { items.front().name; }) {
    for (std::size_t i = 0; i < items.size(); ++i) {
      if (items[i].name == key) return static_cast<int>(i);
    }
  }
  Refuse(field, path, "an index or a name of " + std::string(list));
}

bool OneOf(std::string_view member, std::initializer_list<std::string_view> names) {
  return std::find(names.begin(), names.end(), member) != names.end();
}

}  // namespace

DrivelineParameter DrivelineParameter::Parse(std::string_view path, const DrivelineModel& d,
                                             const std::string& field) {
  DrivelineParameter p;
  std::string_view rest = path;
  if (rest.substr(0, 11) == "excitation.") rest = rest.substr(11);
  if (OneOf(rest, {"speed_rpm", "excitation_scale"})) {
    p.member_ = std::string(rest);
    p.path_ = p.member_;
    return p;
  }
  std::string prefix;
  if (rest.substr(0, 7) == "bodies[") {
    p.part_ = Part::kBody;
    p.index_ = Index(&rest, "bodies", d.bodies, field, path);
    if (!OneOf(rest, {"drag_torque_nm", "viscous_drag_nm_s", "load_torque_nm", "drive_torque_nm", "inertia_kg_m2"})) {
      Refuse(field, path, std::string("one of ") + std::string(kForms));
    }
    prefix = "bodies[" + std::to_string(p.index_) + "].";
  } else if (rest.substr(0, 10) == "couplings[") {
    p.part_ = Part::kCoupling;
    p.index_ = Index(&rest, "couplings", d.couplings, field, path);
    prefix = "couplings[" + std::to_string(p.index_) + "].";
    const DrivelineCoupling& c = d.couplings[p.index_];
    for (const bool drive : {true, false}) {
      const std::string_view list = drive ? "drive_stages" : "coast_stages";
      if (rest.substr(0, list.size() + 1) != std::string(list) + "[") continue;
      p.part_ = drive ? Part::kDriveStage : Part::kCoastStage;
      p.stage_ = Index(&rest, list, drive ? c.drive_stages : c.coast_stages, field, path);
      prefix += std::string(list) + "[" + std::to_string(p.stage_) + "].";
      if (!OneOf(rest, {"knee_rad", "stiffness_nm_per_rad", "damping_nm_s_per_rad"})) {
        Refuse(field, path, std::string("one of ") + std::string(kForms));
      }
    }
    if (p.part_ == Part::kCoupling && !OneOf(rest, {"stiffness_nm_per_rad", "damping_nm_s_per_rad"})) {
      Refuse(field, path, std::string("one of ") + std::string(kForms));
    }
  } else if (rest.substr(0, 7) == "meshes[") {
    p.part_ = Part::kMesh;
    p.index_ = Index(&rest, "meshes", d.meshes, field, path);
    if (!OneOf(rest, {"half_backlash_m", "mesh_stiffness_n_per_m", "damping_ratio"})) {
      Refuse(field, path, std::string("one of ") + std::string(kForms));
    }
    if (rest == "damping_ratio" && d.meshes[p.index_].damping_n_s_per_m) {
      Refuse(field, path, "a mesh without damping_n_s_per_m: this one's coefficient is given, so its "
                          "damping ratio would change nothing");
    }
    prefix = "meshes[" + std::to_string(p.index_) + "].";
  } else {
    Refuse(field, path, std::string("one of ") + std::string(kForms));
  }
  p.member_ = std::string(rest);
  p.path_ = prefix + p.member_;
  return p;
}

DrivelineModel DrivelineParameter::At(const DrivelineModel& base, double value) const {
  DrivelineModel d = base;
  const std::string& m = member_;
  switch (part_) {
    case Part::kExcitation:
      (m == "speed_rpm" ? d.excitation.speed_rpm : d.excitation.excitation_scale) = value;
      break;
    case Part::kBody: {
      DrivelineBody& b = d.bodies[index_];
      (m == "drag_torque_nm"      ? b.drag_torque_nm
       : m == "viscous_drag_nm_s" ? b.viscous_drag_nm_s
       : m == "load_torque_nm"    ? b.load_torque_nm
       : m == "drive_torque_nm"   ? b.drive_torque_nm
                                  : b.inertia_kg_m2) = value;
      break;
    }
    case Part::kCoupling: {
      DrivelineCoupling& c = d.couplings[index_];
      (m == "stiffness_nm_per_rad" ? c.stiffness_nm_per_rad : c.damping_nm_s_per_rad) = value;
      break;
    }
    case Part::kDriveStage:
    case Part::kCoastStage: {
      DrivelineCoupling& c = d.couplings[index_];
      ClutchStage& s = (part_ == Part::kDriveStage ? c.drive_stages : c.coast_stages)[stage_];
      (m == "knee_rad" ? s.knee_rad : m == "stiffness_nm_per_rad" ? s.stiffness_nm_per_rad : s.damping_nm_s_per_rad) = value;
      break;
    }
    case Part::kMesh: {
      DrivelineMesh& mesh = d.meshes[index_];
      (m == "half_backlash_m" ? mesh.half_backlash_m
       : m == "mesh_stiffness_n_per_m" ? mesh.mesh_stiffness_n_per_m
                                      : mesh.damping_ratio) = value;
      break;
    }
  }
  return d;
}

}  // namespace gearrattle::core
