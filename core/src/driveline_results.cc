// A resolved driveline's steady result in physical terms: per contact, per body, and the
// powers in the fixed frame from the orbit's Fourier coefficients (driveline.h).
#include <cmath>
#include <numbers>

#include "gearrattle/driveline.h"
#include "gearrattle/orbit_metrics.h"

namespace gearrattle::core {
namespace {

using Coefficients = std::array<std::complex<double>, 9>;  // k = 0..8, CoordinateMetrics'

// The mean of the product of two signals with these coefficients, both of zero mean
// shares dropped: (1/D) int a b dt = sum_k 1/2 Re(A_k conj B_k) for k >= 1 (the means'
// product is the caller's).
double MeanProduct(const Coefficients& a, const Coefficients& b) {
  double sum = 0.0;
  for (int k = 1; k < 9; ++k) sum += 0.5 * std::real(a[k] * std::conj(b[k]));
  return sum;
}

// The n-th derivative's coefficients: (i k w)^n Q_k.
Coefficients Derivative(const Coefficients& q, double w, int n) {
  Coefficients out{};
  for (int k = 1; k < 9; ++k) out[k] = std::pow(std::complex<double>(0.0, k * w), n) * q[k];
  return out;
}

DrivelineContactResult Contact(const DrivelineModel& d, const DrivelineElement& role,
                               const ClearanceMetrics& m, double duration) {
  DrivelineContactResult c;
  c.name = m.name;
  switch (role.kind) {
    case DrivelineElement::Kind::kMesh:
      c.kind = "mesh";
      c.owner = d.meshes[role.owner].name;
      break;
    case DrivelineElement::Kind::kClutchStage: {
      const DrivelineCoupling& coupling = d.couplings[role.owner];
      c.kind = "clutch stage";
      c.owner = coupling.name;
      c.knee_rad = (role.drive_side ? coupling.drive_stages : coupling.coast_stages)[role.stage].knee_rad;
      break;
    }
    case DrivelineElement::Kind::kBearing:
      c.kind = "bearing";
      c.owner = d.bodies[role.owner].name;
      break;
  }
  c.entries_drive = m.entries_upper;
  c.entries_coast = m.entries_lower;
  c.impact_rate_drive_hz = m.entries_upper / duration;
  c.impact_rate_coast_hz = m.entries_lower / duration;
  c.contact_fraction_drive = m.contact_fraction_upper;
  c.contact_fraction_coast = m.contact_fraction_lower;
  c.impact_velocity_rms = m.impact_velocity_rms;
  c.impact_velocity_max = m.impact_velocity_max;
  const int entries = m.entries_upper + m.entries_lower;
  c.impact_energy_rate_w = 0.5 * role.effective_mass * m.impact_velocity_rms * m.impact_velocity_rms *
                           entries / duration;
  c.rattle_index = RattleIndex(c.impact_energy_rate_w);
  c.dissipated_power_w = m.dissipated_power_w;
  return c;
}

}  // namespace

DrivelineResult DescribeDriveline(const DrivelineModel& d, const ResolvedDriveline& r,
                                  const SystemSteadyResult& result) {
  DrivelineResult out;
  const double duration = result.duration_s;
  for (std::size_t e = 0; e < r.elements.size(); ++e) {
    out.contacts.push_back(Contact(d, r.elements[e], result.clearances[e], duration));
    out.impact_energy_rate_w += out.contacts.back().impact_energy_rate_w;
  }
  out.rattle_index = RattleIndex(out.impact_energy_rate_w);

  const double w = r.omega_rad_s;
  const Coefficients& theta_p = r.prescribed_angle;
  const Coefficients theta_p_rate = Derivative(theta_p, w, 1);
  const double prescribed_speed = r.prescribed >= 0 ? r.nominal_speed_rad_s[r.prescribed] : 0.0;
  // The harmonic torques' coefficients per body: T sin(k w t + phi) = Re(-i T e^(i phi) e^(i k w t)).
  std::vector<Coefficients> torque(d.bodies.size(), Coefficients{});
  for (const DrivelineTorque& t : d.excitation.torques) {
    for (std::size_t i = 0; i < d.bodies.size(); ++i) {
      if (d.bodies[i].name != t.body) continue;
      torque[i][t.order] += std::complex<double>(0.0, -1.0) * d.excitation.excitation_scale *
                            t.amplitude_nm * std::polar(1.0, t.phase_rad);
    }
  }

  double prescribed_power = 0.0, applied_power = 0.0, drag_power = 0.0, viscous_share = 0.0;
  const double prescribed_square_rate = MeanProduct(theta_p_rate, theta_p_rate);
  for (std::size_t i = 0; i < d.bodies.size(); ++i) {
    const DrivelineBody& b = d.bodies[i];
    DrivelineBodyResult body;
    body.name = b.name;
    body.nominal_speed_rpm = r.nominal_speed_rad_s[i] * 60.0 / (2.0 * std::numbers::pi);
    body.prescribed = static_cast<int>(i) == r.prescribed;
    const int q = r.rotation_coordinate[i];
    const Coefficients phi = q >= 0 ? result.coordinates[q].fourier_coefficients : Coefficients{};
    if (q >= 0) {
      const CoordinateMetrics& c = result.coordinates[q];
      body.relative_max_rad = c.max;
      body.relative_min_rad = c.min;
      body.relative_rms_rad = c.rms;
      body.relative_speed_rms_rad_s = c.velocity_rms;
      body.relative_speed_max_rad_s = c.velocity_max;
      body.relative_speed_min_rad_s = c.velocity_min;
    }
    const double ratio = r.ratio[i];
    Coefficients theta{};
    for (int k = 1; k < 9; ++k) {
      theta[k] = ratio * theta_p[k] + phi[k];
      body.orders.push_back({k * d.excitation.firing_order, std::abs(theta[k]), k * w * std::abs(theta[k])});
    }
    if (const int y = r.bearing_coordinate[i]; y >= 0) {
      body.has_bearing = true;
      body.bearing_max_m = result.coordinates[y].max;
      body.bearing_min_m = result.coordinates[y].min;
      body.bearing_rms_m = result.coordinates[y].rms;
    }
    out.bodies.push_back(std::move(body));
    if (q < 0) continue;

    // theta_i = r_i theta_p + phi_i. The prescribed body's torque is the ratio-weighted
    // sum of the other bodies' equations (the couplings among them do no work along the
    // rigid rotation): T_p = sum_i r_i (J_i theta_i'' - T_i(t) + c_i (W_ref,i + theta_i')).
    const double speed = r.nominal_speed_rad_s[i];
    const double mean_torque = b.drive_torque_nm - b.drag_torque_nm - b.load_torque_nm;
    const double reference = b.viscous_drag_to_mean_speed ? 0.0 : speed;
    const Coefficients phi_rate = Derivative(phi, w, 1);
    const Coefficients phi_acceleration = Derivative(phi, w, 2);
    const double c = b.viscous_drag_nm_s;
    if (r.prescribed >= 0) out.prescribed_mean_torque_nm += ratio * (-mean_torque + c * reference);
    prescribed_power += ratio * (b.inertia_kg_m2 * MeanProduct(phi_acceleration, theta_p_rate) -
                                 mean_torque * prescribed_speed - MeanProduct(torque[i], theta_p_rate) +
                                 c * (reference * prescribed_speed + ratio * prescribed_square_rate +
                                      MeanProduct(phi_rate, theta_p_rate)));
    Coefficients theta_rate = Derivative(theta, w, 1);
    applied_power += b.drive_torque_nm * speed + MeanProduct(torque[i], theta_rate);
    drag_power += b.drag_torque_nm * speed;
    out.load_power_w += b.load_torque_nm * speed;
    // The drag's power beyond c_i phi_i'^2, which the system's dissipation holds.
    viscous_share += c * (reference * speed + ratio * ratio * prescribed_square_rate +
                          2.0 * ratio * MeanProduct(theta_p_rate, phi_rate));
  }
  out.input_power_w = prescribed_power + applied_power;
  out.dissipated_power_w = result.dissipated_power_w + viscous_share + drag_power;
  return out;
}

}  // namespace gearrattle::core
