#include "loose_gear.h"

#include <cmath>
#include <numbers>

namespace gearrattle::core::internal {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr std::string_view kPath = "model.loading.loose_gear";

std::string Field(std::string_view name) { return std::string(kPath) + "." + std::string(name); }

}  // namespace

void ResolveLooseGear(const GearPairSpec& g, const LooseGearSpec& loose, double rp, double rg,
                      ViolationCollector* v, Model* m) {
  bool ok = v->RequirePositive(Field("shaft_speed_rpm"), loose.shaft_speed_rpm);
  ok &= v->RequirePositive(Field("firing_order"), loose.firing_order);
  ok &= v->RequireFinite(Field("excitation_scale"), loose.excitation_scale);
  ok &= v->RequireFinite(Field("drag_torque_nm"), loose.drag_torque_nm);
  ok &= v->RequireNonNegative(Field("viscous_drag_nm_s"), loose.viscous_drag_nm_s);
  if (!ok) return;

  // The pinion's motion is prescribed, so only the loose gear's inertia enters.
  m->mass_kg = g.gear_inertia_kg_m2 / (rg * rg);
  const double contact_damping = 2.0 * g.damping_ratio * std::sqrt(g.mesh_stiffness_n_per_m * m->mass_kg);
  const double drag_damping = loose.viscous_drag_nm_s / (rg * rg);  // c_d / R_g^2 on x'
  m->damping_n_s_per_m = contact_damping + drag_damping;
  const double law_free_flight = m->damping_law == DampingLaw::kNonlinear ? 0.0 : contact_damping;
  m->free_flight_damping_n_s_per_m = law_free_flight + drag_damping;

  const double shaft_rate = 2.0 * kPi * loose.shaft_speed_rpm / 60.0;  // W_p, rad/s
  m->omega_rad_s = loose.firing_order * shaft_rate;
  const double gear_rate = shaft_rate * rp / rg;                         // W_g
  m->mean_force_n = (loose.drag_torque_nm + loose.viscous_drag_nm_s * gear_rate) / rg;

  // A_j sin(psi) of the pinion gives m R_p A_j sin(psi) - (c_d R_p / R_g^2) A_j /(j w)
  // cos(psi) on x (the drag sees the speed fluctuation, the integral of A_j): one
  // harmonic C_j sin(psi + delta_j). Without viscous drag delta_j is exactly 0.
  bool have_base = false;
  const std::vector<HarmonicSpec>& given = loose.acceleration_harmonics;
  for (std::size_t i = 0; i < given.size(); ++i) {
    const HarmonicSpec& h = given[i];
    const std::string field = Field("acceleration_harmonics[" + std::to_string(i) + "]");
    bool valid = v->RequireIntInRange(field + ".order", h.order, 1, 64);
    valid &= v->RequireFinite(field + ".amplitude", h.amplitude);
    valid &= v->RequireFinite(field + ".phase_rad", h.phase_rad);
    for (std::size_t j = 0; j < i && valid; ++j) {
      if (given[j].order == h.order) {
        v->Add(field + ".order", std::to_string(h.order), "distinct from the other harmonics'");
        valid = false;
      }
    }
    if (!valid) continue;
    const double a = loose.excitation_scale * h.amplitude * rp;  // R_p A_j, m/s^2 on x
    const double drag_share = drag_damping / (h.order * m->omega_rad_s);
    double amplitude = a * std::hypot(m->mass_kg, drag_share);
    double phase = h.phase_rad + std::atan2(-drag_share, m->mass_kg);
    if (amplitude < 0.0) {  // the same harmonic, half its period later
      amplitude = -amplitude;
      phase += kPi;
    }
    phase = std::remainder(phase, 2.0 * kPi);
    if (h.order == 1) {
      have_base = amplitude > 0.0;
      m->force_amplitude_n = amplitude;
      m->phase_rad = phase;
    } else {
      m->harmonics.push_back({h.order, amplitude, phase});
    }
  }
  if (!have_base) {
    v->Add(Field("acceleration_harmonics"), "no order-1 harmonic",
           "a harmonic of order 1 (the firing frequency) with a non-zero amplitude");
  }
}

}  // namespace gearrattle::core::internal
