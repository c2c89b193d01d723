// A driveline resolved into a coupled system (gearrattle/driveline.h has the frame).
#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <numbers>
#include <queue>

#include "gearrattle/driveline.h"
#include "clutch_stages.h"
#include "system_strobe.h"

namespace gearrattle::core {
namespace {

constexpr double kPi = std::numbers::pi;
using Phasor = std::complex<double>;  // A e^(i phi) stands for A sin(theta + phi)

std::string Item(std::string_view list, std::size_t i) {
  return "driveline." + std::string(list) + "[" + std::to_string(i) + "]";
}

// The validation and the resolution, in the order the rules depend on each other: names
// first, then the values of each part, then the ratios the parts imply.
class Resolver {
 public:
  Resolver(const DrivelineModel& d, const SystemLimits& limits) : d_(d), limits_(limits) {}

  ResolvedDriveline Run() {
    CheckSize();
    CheckBodies();
    CheckExcitation();
    CheckCouplings();
    CheckMeshes();
    // The walk needs only the names, so a body out of reach is reported with the rest.
    if (index_.count(d_.excitation.body) > 0) PropagateRatios();
    CheckBearings();
    v_.ThrowIfAny();
    Build();
    CheckGeneratedNames();
    v_.ThrowIfAny();
    return std::move(out_);
  }

 private:
  // The body called `name`, or -1 with a violation of `field`.
  int Body(const std::string& name, const std::string& field) {
    const auto it = index_.find(name);
    if (it != index_.end()) return it->second;
    v_.Add(field, "'" + name + "'", "the name of one of driveline.bodies");
    return -1;
  }

  // What the system may hold, before anything is sized by the driveline.
  void CheckSize() {
    std::size_t coordinates = d_.bodies.size(), elements = d_.meshes.size();
    for (const DrivelineBody& b : d_.bodies) {
      coordinates += b.bearing.has_value();
      elements += b.bearing.has_value();
    }
    for (const DrivelineCoupling& c : d_.couplings) elements += c.drive_stages.size() + c.coast_stages.size();
    // The prescribed body has no coordinate.
    if (coordinates > static_cast<std::size_t>(limits_.max_coordinates) + 1) {
      v_.AddDerived("driveline.bodies", "coordinates (bodies and bearings)", std::to_string(coordinates),
                    "at most " + std::to_string(limits_.max_coordinates + 1) +
                        " (the system's limit of coordinates, and the prescribed body)");
    }
    if (elements > static_cast<std::size_t>(limits_.max_clearances)) {
      v_.AddDerived("driveline.meshes", "contact elements (meshes, clutch stages, bearings)",
                    std::to_string(elements),
                    "at most " + std::to_string(limits_.max_clearances) + " (the system's limit of clearances)");
    }
    v_.ThrowIfAny();
  }

  // Each name once in its list (the results are named after them).
  template <class Part>
  void RequireDistinctNames(std::string_view list, const std::vector<Part>& parts) {
    std::map<std::string, int> seen;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      if (!seen.emplace(parts[i].name, static_cast<int>(i)).second) {
        v_.Add(Item(list, i) + ".name", "'" + parts[i].name + "'", "a name no other of " + std::string(list) + " has");
      }
    }
  }

  // The names the system is built with ("<body>.y", "<coupling> drive stage 2", "<body>
  // bearing", the meshes') must not collide: its results are read back by them.
  void CheckGeneratedNames() {
    std::map<std::string, int> coordinates, contacts;
    for (const std::string& n : out_.system.coordinates) {
      if (!coordinates.emplace(n, 0).second) {
        v_.Add("driveline.bodies", "a coordinate named '" + n + "' twice",
               "names that do not collide (a body's translation is '<body>.y')");
      }
    }
    for (const ClearanceSpec& c : out_.system.clearances) {
      if (!contacts.emplace(c.name, 0).second) {
        v_.Add("driveline.meshes", "a contact named '" + c.name + "' twice",
               "names that do not collide (a clutch stage is '<coupling> drive stage <k>', a "
               "bearing's play '<body> bearing')");
      }
    }
  }

  void CheckBodies() {
    if (d_.bodies.empty()) v_.Add("driveline.bodies", "none", "at least one body");
    for (std::size_t i = 0; i < d_.bodies.size(); ++i) {
      const DrivelineBody& b = d_.bodies[i];
      const std::string field = Item("bodies", i);
      if (b.name.empty()) v_.Add(field + ".name", "empty", "a name");
      if (!index_.emplace(b.name, static_cast<int>(i)).second) {
        v_.Add(field + ".name", "'" + b.name + "'", "a name no other body has");
      }
      v_.RequireNonNegative(field + ".inertia_kg_m2", b.inertia_kg_m2);
      v_.RequireFinite(field + ".drag_torque_nm", b.drag_torque_nm);
      v_.RequireNonNegative(field + ".viscous_drag_nm_s", b.viscous_drag_nm_s);
      v_.RequireFinite(field + ".load_torque_nm", b.load_torque_nm);
      v_.RequireFinite(field + ".drive_torque_nm", b.drive_torque_nm);
      if (b.bearing) {
        v_.RequirePositive(field + ".bearing.mass_kg", b.bearing->mass_kg);
        v_.RequirePositive(field + ".bearing.stiffness_n_per_m", b.bearing->stiffness_n_per_m);
        v_.RequireNonNegative(field + ".bearing.damping_n_s_per_m", b.bearing->damping_n_s_per_m);
        v_.RequireNonNegative(field + ".bearing.clearance_m", b.bearing->clearance_m);
      }
    }
  }

  void CheckHarmonicOrder(const std::string& field, int order, std::vector<int>* seen) {
    if (!v_.RequireIntInRange(field, order, 1, kMaxDrivelineOrder)) return;
    for (int s : *seen) {
      if (s == order) v_.Add(field, std::to_string(order), "distinct from the other harmonics'");
    }
    seen->push_back(order);
  }

  void CheckExcitation() {
    const DrivelineExcitation& e = d_.excitation;
    const std::string field = "driveline.excitation";
    const int body = Body(e.body, field + ".body");
    v_.RequirePositive(field + ".speed_rpm", e.speed_rpm);
    v_.RequirePositive(field + ".firing_order", e.firing_order);
    v_.RequireFinite(field + ".excitation_scale", e.excitation_scale);
    if (e.prescribed) out_.prescribed = body;
    if (!e.prescribed && !e.acceleration_harmonics.empty()) {
      v_.Add(field + ".acceleration_harmonics", std::to_string(e.acceleration_harmonics.size()) +
             " harmonics with prescribed false", "none: only a prescribed body's motion has them");
    }
    std::vector<int> seen;
    for (std::size_t j = 0; j < e.acceleration_harmonics.size(); ++j) {
      const HarmonicSpec& h = e.acceleration_harmonics[j];
      const std::string at = field + ".acceleration_harmonics[" + std::to_string(j) + "]";
      CheckHarmonicOrder(at + ".order", h.order, &seen);
      v_.RequireFinite(at + ".amplitude", h.amplitude);
      v_.RequireFinite(at + ".phase_rad", h.phase_rad);
    }
    for (std::size_t j = 0; j < e.torques.size(); ++j) {
      const DrivelineTorque& t = e.torques[j];
      const std::string at = field + ".torques[" + std::to_string(j) + "]";
      const int on = Body(t.body, at + ".body");
      if (on >= 0 && on == out_.prescribed) {
        v_.Add(at + ".body", "'" + t.body + "', the prescribed body",
               "another body: the prescribed body's motion is given, a torque on it does nothing");
      }
      v_.RequireIntInRange(at + ".order", t.order, 1, kMaxDrivelineOrder);
      v_.RequireFinite(at + ".amplitude_nm", t.amplitude_nm);
      v_.RequireFinite(at + ".phase_rad", t.phase_rad);
    }
    if (out_.prescribed >= 0) {
      const DrivelineBody& p = d_.bodies[out_.prescribed];
      const std::string at = Item("bodies", out_.prescribed);
      for (const auto& [name, value] : {std::pair{".drag_torque_nm", p.drag_torque_nm},
                                        {".viscous_drag_nm_s", p.viscous_drag_nm_s},
                                        {".load_torque_nm", p.load_torque_nm},
                                        {".drive_torque_nm", p.drive_torque_nm}}) {
        if (value != 0.0) {
          v_.Add(at + name, FormatDouble(value),
                 "0 on the prescribed body: its motion is given, its torques act on no other body");
        }
      }
    }
    for (std::size_t i = 0; i < d_.bodies.size(); ++i) {
      if (static_cast<int>(i) != out_.prescribed) {
        v_.RequirePositive(Item("bodies", i) + ".inertia_kg_m2", d_.bodies[i].inertia_kg_m2);
      }
    }
  }

  // The two ends of a coupling or mesh, checked; false when either is unusable.
  bool Ends(const std::string& field, const std::string& a_key, const std::string& a,
            const std::string& b_key, const std::string& b, int* ia, int* ib) {
    *ia = Body(a, field + "." + a_key);
    *ib = Body(b, field + "." + b_key);
    if (*ia >= 0 && *ia == *ib) {
      v_.Add(field + "." + b_key, "'" + b + "', the same body as " + a_key, "another body");
    }
    return *ia >= 0 && *ib >= 0 && *ia != *ib;
  }

  void CheckCouplings() {
    RequireDistinctNames("couplings", d_.couplings);
    for (std::size_t i = 0; i < d_.couplings.size(); ++i) {
      const DrivelineCoupling& c = d_.couplings[i];
      const std::string field = Item("couplings", i);
      int a = -1, b = -1;
      if (Ends(field, "input", c.input, "output", c.output, &a, &b)) edges_.push_back({a, b, 1.0, field});
      const bool k_ok = v_.RequireNonNegative(field + ".stiffness_nm_per_rad", c.stiffness_nm_per_rad);
      const bool c_ok = v_.RequireNonNegative(field + ".damping_nm_s_per_rad", c.damping_nm_s_per_rad);
      if (c.is_clutch()) {
        if (c.stiffness_nm_per_rad != 0.0 || c.damping_nm_s_per_rad != 0.0) {
          v_.Add(field + ".stiffness_nm_per_rad", FormatDouble(c.stiffness_nm_per_rad),
                 "0 with stages: a clutch damper's stiffness and damping are its stages'");
        }
        internal::CheckClutchStages(field + ".drive_stages", c.drive_stages, &v_);
        internal::CheckClutchStages(field + ".coast_stages", c.coast_stages, &v_);
      } else if (k_ok && c_ok && c.stiffness_nm_per_rad == 0.0 && c.damping_nm_s_per_rad == 0.0) {
        v_.Add(field + ".stiffness_nm_per_rad", "0 with no damping and no stages",
               "> 0: a shaft needs a stiffness or a damping, a clutch damper its stages");
      }
    }
  }

  double Radius(const std::string& field, const std::string& side, double given, int teeth,
                const DrivelineMesh& m) {
    if (given != 0.0) {
      return v_.RequirePositive(field + "." + side + "_base_radius_m", given) ? given : 0.0;
    }
    if (teeth <= 0 || !(m.module_mm > 0.0)) {
      v_.Add(field + "." + side + "_base_radius_m", "0, and no " + side + "_teeth with module_mm",
             "> 0, or " + side + "_teeth >= 1 with module_mm > 0");
      return 0.0;
    }
    if (!v_.RequireInRange(field + ".pressure_angle_deg", m.pressure_angle_deg, 0.0, 90.0, false)) return 0.0;
    return m.module_mm * 1e-3 * teeth * std::cos(m.pressure_angle_deg * kPi / 180.0) / 2.0;
  }

  void CheckMeshes() {
    RequireDistinctNames("meshes", d_.meshes);
    radii_.resize(d_.meshes.size());
    for (std::size_t i = 0; i < d_.meshes.size(); ++i) {
      const DrivelineMesh& m = d_.meshes[i];
      const std::string field = Item("meshes", i);
      if (m.name.empty()) v_.Add(field + ".name", "empty", "a name");
      int a = -1, b = -1;
      const bool ends = Ends(field, "driver", m.driver, "driven", m.driven, &a, &b);
      const double ra = Radius(field, "driver", m.driver_base_radius_m, m.driver_teeth, m);
      const double rb = Radius(field, "driven", m.driven_base_radius_m, m.driven_teeth, m);
      radii_[i] = {ra, rb};
      // A mesh with a bad radius still joins its bodies (their ratio is then unknown).
      if (ends) edges_.push_back({a, b, ra > 0.0 && rb > 0.0 ? ra / rb : 0.0, field});
      v_.RequirePositive(field + ".half_backlash_m", m.half_backlash_m);
      v_.RequirePositive(field + ".mesh_stiffness_n_per_m", m.mesh_stiffness_n_per_m);
      v_.RequireNonNegative(field + ".damping_ratio", m.damping_ratio);
      if (m.damping_n_s_per_m) v_.RequireNonNegative(field + ".damping_n_s_per_m", *m.damping_n_s_per_m);
    }
  }

  // Every body's ratio to the excitation body, walking couplings and meshes from it.
  void PropagateRatios() {
    const std::size_t n = d_.bodies.size();
    out_.ratio.assign(n, 0.0);
    std::vector<bool> reached(n, false);
    const int start = index_.at(d_.excitation.body);
    reached[start] = true;
    out_.ratio[start] = 1.0;
    std::queue<int> todo;
    todo.push(start);
    while (!todo.empty()) {
      const int at = todo.front();
      todo.pop();
      for (Edge& e : edges_) {
        if (e.a != at && e.b != at) continue;
        const int other = e.a == at ? e.b : e.a;
        const bool known = e.factor > 0.0;
        const double ratio = !known ? 1.0 : e.a == at ? out_.ratio[at] * e.factor : out_.ratio[at] / e.factor;
        if (!reached[other]) {
          reached[other] = true;
          out_.ratio[other] = ratio;
          todo.push(other);
        } else if (known && !e.reported && std::abs(ratio - out_.ratio[other]) > 1e-9 * std::abs(out_.ratio[other])) {
          e.reported = true;  // once, not again from its other end
          v_.Add(e.field, "a ratio of " + FormatDouble(ratio) + " for '" + d_.bodies[other].name +
                 "', " + FormatDouble(out_.ratio[other]) + " by another path",
                 "ratios that agree around every loop (this train would lock)");
        }
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!reached[i]) {
        v_.Add(Item("bodies", i) + ".name", "'" + d_.bodies[i].name + "'",
               "a body joined by couplings and meshes to the excitation's body '" +
               d_.excitation.body + "' (this one is in none of them, or only with others like it)");
      }
    }
  }

  void CheckBearings() {
    for (std::size_t i = 0; i < d_.bodies.size(); ++i) {
      if (!d_.bodies[i].bearing) continue;
      int meshes = 0;
      for (const DrivelineMesh& m : d_.meshes) meshes += (m.driver == d_.bodies[i].name) + (m.driven == d_.bodies[i].name);
      if (meshes != 1) {
        v_.Add(Item("bodies", i) + ".bearing", "a body in " + std::to_string(meshes) + " meshes",
               "a body in exactly one mesh: its bearing moves along that mesh's line of action");
      }
    }
  }

  // Adds k w w^T to `matrix`.
  static void AddOuter(const std::vector<double>& w, double k, SystemModel::Matrix* matrix) {
    for (std::size_t i = 0; i < w.size(); ++i) {
      for (std::size_t j = 0; j < w.size(); ++j) (*matrix)[i][j] += k * w[i] * w[j];
    }
  }

  void AddElement(std::string name, const std::vector<double>& w, std::optional<double> upper,
                  std::optional<double> lower, double k, double c, DrivelineElement role) {
    SystemModel& s = out_.system;
    double inverse = 0.0;
    for (std::size_t i = 0; i < w.size(); ++i) inverse += w[i] * w[i] / s.mass[i][i];
    role.effective_mass = 1.0 / inverse;
    double turning = 0.0;  // the largest entry on an angle
    for (std::size_t i = 0; i < w.size(); ++i) {
      if (rotation_[i]) turning = std::max(turning, std::abs(w[i]));
    }
    for (const std::optional<double>& stop : {upper, lower}) {
      if (!stop || *stop == 0.0) continue;
      if (turning > 0.0) {
        scale_ = std::max(scale_, std::abs(*stop) / turning);
      } else {
        translation_scale_ = std::max(translation_scale_, std::abs(*stop));
      }
    }
    s.clearances.push_back({std::move(name), w, upper, lower, k, c});
    out_.elements.push_back(role);
  }

  // w of a rotation difference: +scale_a on a's angle, -scale_b on b's (the prescribed
  // body has none).
  std::vector<double> Direction(int a, double scale_a, int b, double scale_b) const {
    std::vector<double> w(out_.system.size(), 0.0);
    if (out_.rotation_coordinate[a] >= 0) w[out_.rotation_coordinate[a]] += scale_a;
    if (out_.rotation_coordinate[b] >= 0) w[out_.rotation_coordinate[b]] -= scale_b;
    return w;
  }

  void BuildCoordinates() {
    const std::size_t n = d_.bodies.size();
    out_.rotation_coordinate.assign(n, -1);
    out_.bearing_coordinate.assign(n, -1);
    SystemModel& s = out_.system;
    std::vector<double> masses;
    for (std::size_t i = 0; i < n; ++i) {
      const DrivelineBody& b = d_.bodies[i];
      if (static_cast<int>(i) != out_.prescribed) {
        out_.rotation_coordinate[i] = s.size();
        s.coordinates.push_back(b.name);
        masses.push_back(b.inertia_kg_m2);
        rotation_.push_back(true);
      }
      if (b.bearing) {
        out_.bearing_coordinate[i] = s.size();
        s.coordinates.push_back(b.name + ".y");
        masses.push_back(b.bearing->mass_kg);
        rotation_.push_back(false);
      }
    }
    const int size = s.size();
    if (size == 0) {
      v_.Add("driveline.bodies", "only the prescribed body", "a body that moves");
      return;
    }
    s.mass.assign(size, std::vector<double>(size, 0.0));
    s.stiffness = s.damping = s.mass;
    for (int i = 0; i < size; ++i) s.mass[i][i] = masses[i];
  }

  void BuildMeshes() {
    for (std::size_t i = 0; i < d_.meshes.size(); ++i) {
      const DrivelineMesh& m = d_.meshes[i];
      const int a = index_.at(m.driver), b = index_.at(m.driven);
      const auto [ra, rb] = radii_[i];
      std::vector<double> w = Direction(a, ra, b, rb);
      if (out_.bearing_coordinate[a] >= 0) w[out_.bearing_coordinate[a]] += 1.0;
      if (out_.bearing_coordinate[b] >= 0) w[out_.bearing_coordinate[b]] -= 1.0;
      double compliance = 0.0;  // 1 / m_e of the two rotations
      if (a != out_.prescribed) compliance += ra * ra / d_.bodies[a].inertia_kg_m2;
      if (b != out_.prescribed) compliance += rb * rb / d_.bodies[b].inertia_kg_m2;
      const double c = m.damping_n_s_per_m ? *m.damping_n_s_per_m
                                           : 2.0 * m.damping_ratio * std::sqrt(m.mesh_stiffness_n_per_m / compliance);
      if (m.linear_damping) AddOuter(w, c, &out_.system.damping);
      DrivelineElement role{DrivelineElement::Kind::kMesh, static_cast<int>(i)};
      AddElement(m.name, w, m.half_backlash_m, -m.half_backlash_m, m.mesh_stiffness_n_per_m,
                 m.linear_damping ? 0.0 : c, role);
    }
  }

  void BuildCouplings() {
    for (std::size_t i = 0; i < d_.couplings.size(); ++i) {
      const DrivelineCoupling& c = d_.couplings[i];
      const std::vector<double> w = Direction(index_.at(c.input), 1.0, index_.at(c.output), 1.0);
      if (!c.is_clutch()) {
        AddOuter(w, c.stiffness_nm_per_rad, &out_.system.stiffness);
        AddOuter(w, c.damping_nm_s_per_rad, &out_.system.damping);
        continue;
      }
      // A first stage from 0 that both sides share is linear: it goes into K and C, and
      // the stages beyond it add what they add to it.
      ClutchStage base;
      if (!c.drive_stages.empty() && !c.coast_stages.empty()) {
        const ClutchStage& d = c.drive_stages.front();
        const ClutchStage& s = c.coast_stages.front();
        if (d.knee_rad == 0.0 && s.knee_rad == 0.0 && d.stiffness_nm_per_rad == s.stiffness_nm_per_rad &&
            d.damping_nm_s_per_rad == s.damping_nm_s_per_rad) {
          base = d;
        }
      }
      AddOuter(w, base.stiffness_nm_per_rad, &out_.system.stiffness);
      AddOuter(w, base.damping_nm_s_per_rad, &out_.system.damping);
      for (const bool drive : {true, false}) {
        const std::vector<ClutchStage>& stages = drive ? c.drive_stages : c.coast_stages;
        double k = base.stiffness_nm_per_rad, damping = base.damping_nm_s_per_rad;
        for (std::size_t s = 0; s < stages.size(); ++s) {
          const double dk = stages[s].stiffness_nm_per_rad - k, dc = stages[s].damping_nm_s_per_rad - damping;
          k = stages[s].stiffness_nm_per_rad;
          damping = stages[s].damping_nm_s_per_rad;
          if (!(dk > 0.0)) continue;  // no spring engages here (a free play goes on)
          DrivelineElement role{DrivelineElement::Kind::kClutchStage, static_cast<int>(i), drive,
                                static_cast<int>(s)};
          const std::string name = c.name + (drive ? " drive" : " coast") + " stage " + std::to_string(s + 1);
          const double knee = stages[s].knee_rad;
          AddElement(name, w, drive ? std::optional<double>(knee) : std::nullopt,
                     drive ? std::nullopt : std::optional<double>(-knee), dk, dc, role);
        }
      }
    }
  }

  void BuildBearings() {
    for (std::size_t i = 0; i < d_.bodies.size(); ++i) {
      const std::optional<DrivelineBearing>& bearing = d_.bodies[i].bearing;
      if (!bearing) continue;
      const int y = out_.bearing_coordinate[i];
      std::vector<double> w(out_.system.size(), 0.0);
      w[y] = 1.0;
      if (bearing->clearance_m == 0.0) {
        out_.system.stiffness[y][y] += bearing->stiffness_n_per_m;
        out_.system.damping[y][y] += bearing->damping_n_s_per_m;
        continue;
      }
      DrivelineElement role{DrivelineElement::Kind::kBearing, static_cast<int>(i)};
      AddElement(d_.bodies[i].name + " bearing", w, bearing->clearance_m, -bearing->clearance_m,
                 bearing->stiffness_n_per_m, bearing->damping_n_s_per_m, role);
    }
  }

  // Mean torques, the drags, the base excitation of the prescribed body and the harmonic
  // torques, as the system's forcing.
  void BuildForcing() {
    const DrivelineExcitation& e = d_.excitation;
    SystemModel& s = out_.system;
    const double shaft = 2.0 * kPi * e.speed_rpm / 60.0;
    out_.omega_rad_s = e.firing_order * shaft;
    const double w = out_.omega_rad_s;
    s.forcing.frequency_hz = w / (2.0 * kPi);
    s.forcing.mean.assign(s.size(), 0.0);
    out_.nominal_speed_rad_s.assign(d_.bodies.size(), 0.0);
    std::map<int, std::vector<Phasor>> orders;
    auto at_order = [&](int order) -> std::vector<Phasor>& {
      auto [it, fresh] = orders.try_emplace(order);
      if (fresh) it->second.assign(s.size(), Phasor{});
      return it->second;
    };
    for (std::size_t i = 0; i < d_.bodies.size(); ++i) {
      const DrivelineBody& b = d_.bodies[i];
      out_.nominal_speed_rad_s[i] = out_.ratio[i] * shaft;
      const int q = out_.rotation_coordinate[i];
      if (q < 0) continue;
      const double ground_share = b.viscous_drag_to_mean_speed ? 0.0 : b.viscous_drag_nm_s * out_.nominal_speed_rad_s[i];
      s.forcing.mean[q] = b.drive_torque_nm - b.drag_torque_nm - b.load_torque_nm - ground_share;
      s.damping[q][q] += b.viscous_drag_nm_s;
    }
    for (const HarmonicSpec& h : e.acceleration_harmonics) {
      const Phasor a = e.excitation_scale * h.amplitude * std::polar(1.0, h.phase_rad);
      const double jw = h.order * w;
      // theta_p = -A / (j w)^2 sin(psi) = Re(Q e^(i j w t)) with Q = i A e^(i phi) / (j w)^2.
      out_.prescribed_angle[h.order] += Phasor(0.0, 1.0) * a / (jw * jw);
      // theta_i = r_i theta_p + phi_i: -J_i r_i theta_p'' - c_i r_i theta_p' on phi_i, with
      // theta_p'' = A sin(psi) and theta_p' = -A / (j w) cos(psi).
      for (std::size_t i = 0; i < d_.bodies.size(); ++i) {
        const int q = out_.rotation_coordinate[i];
        if (q < 0) continue;
        const DrivelineBody& b = d_.bodies[i];
        at_order(h.order)[q] += out_.ratio[i] * a * Phasor(-b.inertia_kg_m2, b.viscous_drag_nm_s / jw);
      }
    }
    for (const DrivelineTorque& t : e.torques) {
      const int q = out_.rotation_coordinate[index_.at(t.body)];
      at_order(t.order)[q] += e.excitation_scale * t.amplitude_nm * std::polar(1.0, t.phase_rad);
    }
    for (const auto& [order, phasors] : orders) {
      SystemHarmonic h{order, {}, {}};
      for (const Phasor& p : phasors) {
        h.amplitude.push_back(std::abs(p));
        h.phase_rad.push_back(std::abs(p) > 0.0 ? std::arg(p) : 0.0);
      }
      s.forcing.harmonics.push_back(std::move(h));
    }
  }

  // Without a prescribed body the driveline turns freely: its rigid rotation (every body
  // at its ratio) has no stiffness, so its mean torques must balance at the nominal
  // speeds, or the speed drifts away from them. Even balanced, its angle is neutral and
  // the rounding of the balance (1e-16 of the torques) moves it by more each period than
  // the strobe's tolerance, so the steady state is not found: refused, with the reason.
  void CheckFreeRotation() {
    if (out_.prescribed >= 0) return;
    double torque = 0.0, scale = 0.0;
    for (std::size_t i = 0; i < d_.bodies.size(); ++i) {
      const double share = out_.ratio[i] * out_.system.forcing.mean[out_.rotation_coordinate[i]];
      torque += share;
      scale += std::abs(share);
    }
    if (std::abs(torque) > 1e-9 * scale) {
      v_.AddDerived("driveline.excitation.prescribed", "net mean torque", FormatDouble(torque) + " N m",
                    "0 with prescribed false: the drive, load and drag torques (and the viscous "
                    "drags at the nominal speeds), each times its body's ratio, must balance, or "
                    "the speed drifts");
      return;
    }
    v_.Add("driveline.excitation.prescribed", "false",
           "true: a driveline that turns freely under torques alone has a neutral angle that no "
           "steady state fixes (not supported yet); prescribe the body whose speed is held (an "
           "engine's flywheel, a motor) and give the other excitations as torques");
  }

  void Build() {
    BuildCoordinates();
    if (!v_.empty()) return;
    BuildForcing();
    BuildMeshes();
    BuildCouplings();
    BuildBearings();
    CheckFreeRotation();
    out_.coordinate_scale = scale_ > 0.0 ? scale_ : translation_scale_ > 0.0 ? translation_scale_ : 1.0;
  }

  struct Edge {
    int a, b;
    double factor;  // r_b = r_a * factor; 0 when a radius is bad
    std::string field;
    bool reported = false;
  };

  const DrivelineModel& d_;
  ViolationCollector v_;
  std::map<std::string, int> index_;
  std::vector<Edge> edges_;
  std::vector<std::pair<double, double>> radii_;
  const SystemLimits& limits_;
  ResolvedDriveline out_;
  std::vector<bool> rotation_;  // per coordinate: an angle (else a bearing's translation)
  double scale_ = 0.0, translation_scale_ = 0.0;
};

}  // namespace

ResolvedDriveline ResolveDriveline(const DrivelineModel& driveline, const SystemLimits& limits) {
  return Resolver(driveline, limits).Run();
}

double DrivelineStrobeTolerance(const ResolvedDriveline& resolved, const SolverOptions& solver) {
  constexpr double kExactRelativeTolerance = 1e-11;
  return resolved.coordinate_scale * (solver.kind == SolverKind::kExact
                                          ? kExactRelativeTolerance
                                          : internal::kSystemCvodeRelativeTolerance);
}

}  // namespace gearrattle::core
